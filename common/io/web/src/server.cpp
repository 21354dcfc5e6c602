#include "hvt/web/server.hpp"

#include <arpa/inet.h>
#include <civetweb.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hvt/core/error.hpp"
#include "hvt/web/json.hpp"

namespace hvt::web {

struct Server::Route {
  enum class Kind { kGet, kPost, kAsset, kDirectory, kWebSocket } kind;
  std::string path;  // URL path (prefix for a directory)
  Handler handler;
  std::string content_type, content;  // asset
  std::string dir;                    // directory
  bool needs_token = false;
  Channel* channel = nullptr;
  Server* server = nullptr;
};

namespace {

int OnRequest(mg_connection* conn, void* cbdata) {
  auto* r = static_cast<Server::Route*>(cbdata);
  return r->server->ServeGuarded(conn, *r);
}

int OnWsConnect(const mg_connection* conn, void* cbdata) {
  try {
    return static_cast<Server::Route*>(cbdata)->server->AcceptWebSocket(conn) ? 0 : 1;
  } catch (...) {
    return 1;  // refuse, never throw into civetweb
  }
}
void OnWsReady(mg_connection* conn, void* cbdata);
int OnWsData(mg_connection*, int bits, char*, size_t, void*) {
  // Browsers only listen; a close frame ends the connection, anything else is ignored.
  return (bits & 0x0f) == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE ? 0 : 1;
}
void OnWsClose(const mg_connection* conn, void* cbdata);

const char* StatusText(int s) {
  switch (s) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 409:
      return "Conflict";
    case 413:
      return "Payload Too Large";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
    default:
      return s < 400 ? "OK" : s < 500 ? "Bad Request" : "Internal Server Error";
  }
}

void Send(mg_connection* conn, const Response& r) {
  mg_printf(conn,
            "HTTP/1.1 %d %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\n"
            "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n\r\n",
            r.status, StatusText(r.status), r.content_type.c_str(), r.body.size());
  if (!r.body.empty()) mg_write(conn, r.body.data(), r.body.size());
}

bool ReadBody(mg_connection* conn, std::string& body) {
  constexpr std::size_t kMax = 64 * 1024;
  char buf[4096];
  for (;;) {
    const int n = mg_read(conn, buf, sizeof buf);
    if (n <= 0) return true;
    body.append(buf, static_cast<std::size_t>(n));
    if (body.size() > kMax) return false;
  }
}

}  // namespace

std::string Request::Query(const std::string& name) const {
  char buf[512];
  const int n = mg_get_var(query.c_str(), query.size(), name.c_str(), buf, sizeof buf);
  return n < 0 ? std::string() : std::string(buf, static_cast<std::size_t>(n));
}

Response Response::Json(const std::string& body, int status) {
  Response r;
  r.status = status;
  r.body = body;
  return r;
}

Response Response::Error(int status, const std::string& message) {
  return Json(Dump(nlohmann::json{{"error", message}}), status);
}

std::string RandomToken() {
  unsigned char b[16] = {};
  std::ifstream f("/dev/urandom", std::ios::binary);
  if (!f.read(reinterpret_cast<char*>(b), sizeof b)) {
    throw std::runtime_error("cannot read /dev/urandom for the web token");
  }
  char hex[33];
  for (int i = 0; i < 16; ++i) std::snprintf(hex + 2 * i, 3, "%02x", b[i]);
  return std::string(hex, 32);
}

const char* MimeType(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::size_t n = std::strlen(e);
    return path.size() >= n && path.compare(path.size() - n, n, e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".png")) return "image/png";
  if (ends(".csv")) return "text/csv; charset=utf-8";
  return "application/octet-stream";
}

// --- Channel ---------------------------------------------------------------------------

Channel::Channel(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {
  sender_ = std::thread([this] { Run(); });
}

Channel::~Channel() { Stop(); }

void Channel::Stop() {
  {
    std::lock_guard<std::mutex> lock(qmu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (sender_.joinable()) sender_.join();
}

void Channel::Push(std::string frame) {
  if (listeners_.load(std::memory_order_relaxed) == 0) return;  // nobody listens
  {
    std::lock_guard<std::mutex> lock(qmu_);  // the queue only: never a browser's socket
    if (queue_.size() >= capacity_) {
      queue_.pop_front();
      dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    queue_.push_back(std::move(frame));
  }
  cv_.notify_one();
}

std::size_t Channel::clients() const { return listeners_.load(); }

void Channel::Add(mg_connection* c) {
  {
    std::lock_guard<std::mutex> lock(cmu_);
    fresh_.insert(c);
    listeners_.store(clients_.size() + fresh_.size());
  }
  {
    std::lock_guard<std::mutex> lock(qmu_);
    wake_ = true;
  }
  cv_.notify_one();
}

void Channel::Remove(const mg_connection* c) {
  // civetweb frees the connection after this returns; the sender writes under cmu_, so it
  // never writes to a connection that is gone.
  std::lock_guard<std::mutex> lock(cmu_);
  clients_.erase(const_cast<mg_connection*>(c));
  fresh_.erase(const_cast<mg_connection*>(c));
  listeners_.store(clients_.size() + fresh_.size());
}

void Channel::Run() {
  for (;;) {
    std::deque<std::string> frames;
    {
      std::unique_lock<std::mutex> lock(qmu_);
      cv_.wait(lock, [&] { return stop_ || wake_ || !queue_.empty(); });
      if (stop_) return;
      wake_ = false;
      frames.swap(queue_);
    }
    std::lock_guard<std::mutex> lock(cmu_);
    // Newly connected browsers first get their first frame (meshes, the table so far).
    for (mg_connection* c : fresh_) {
      if (first_) {
        std::string frame;
        try {
          frame = first_();
        } catch (...) {
          frame.clear();  // nothing first for this browser; never end the sender thread
        }
        if (!frame.empty()) {
          mg_websocket_write(c, MG_WEBSOCKET_OPCODE_TEXT, frame.data(), frame.size());
        }
      }
      clients_.insert(c);
    }
    fresh_.clear();
    for (const std::string& frame : frames) {
      for (mg_connection* c : clients_) {
        mg_websocket_write(c, MG_WEBSOCKET_OPCODE_TEXT, frame.data(), frame.size());
      }
      sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

// --- Server ----------------------------------------------------------------------------

namespace {

void OnWsReady(mg_connection* conn, void* cbdata) {
  try {
    static_cast<Server::Route*>(cbdata)->channel->Add(conn);
  } catch (...) {
    // not added (out of memory): the browser gets no frames; never throw into civetweb
  }
}

void OnWsClose(const mg_connection* conn, void* cbdata) {
  auto* r = static_cast<Server::Route*>(cbdata);
  try {
    r->server->WebSocketClosed(conn);  // first: a listener gone means its slot is free
    r->channel->Remove(conn);
  } catch (...) {
    // erase does not throw; a lock could only fail on a broken mutex
  }
}

/// Every accepted TCP socket of this process on local port `local_port`: fd and peer.
struct Accepted {
  int fd;
  std::string address;  // the peer's, as text
  int port;             // the peer's
};
std::vector<Accepted> AcceptedSockets(int local_port) {
  std::vector<Accepted> r;
  DIR* d = opendir("/proc/self/fd");
  if (d == nullptr) return r;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const int fd = std::atoi(e->d_name);
    sockaddr_storage peer{}, local{};
    socklen_t pl = sizeof peer, ll = sizeof local;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &ll) != 0) continue;
    if (getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &pl) != 0) continue;
    char text[INET6_ADDRSTRLEN] = {};
    if (peer.ss_family == AF_INET && local.ss_family == AF_INET) {
      const auto* p = reinterpret_cast<const sockaddr_in*>(&peer);
      if (ntohs(reinterpret_cast<const sockaddr_in*>(&local)->sin_port) != local_port) continue;
      inet_ntop(AF_INET, &p->sin_addr, text, sizeof text);
      r.push_back({fd, text, ntohs(p->sin_port)});
    } else if (peer.ss_family == AF_INET6 && local.ss_family == AF_INET6) {
      const auto* p = reinterpret_cast<const sockaddr_in6*>(&peer);
      if (ntohs(reinterpret_cast<const sockaddr_in6*>(&local)->sin6_port) != local_port) continue;
      inet_ntop(AF_INET6, &p->sin6_addr, text, sizeof text);
      r.push_back({fd, text, ntohs(p->sin6_port)});
    }
  }
  closedir(d);
  return r;
}

/// Is `host` (a Host header: NAME[:PORT]) this server as a browser names it: an IP literal or
/// localhost, at `port`?
bool OwnHost(const std::string& host, int port) {
  std::string name, p;
  if (!host.empty() && host.front() == '[') {  // [IPv6]:PORT
    const std::size_t close = host.find(']');
    if (close == std::string::npos) return false;
    name = host.substr(1, close - 1);
    if (close + 1 < host.size()) {
      if (host[close + 1] != ':') return false;
      p = host.substr(close + 2);
    }
    in6_addr a6{};
    if (inet_pton(AF_INET6, name.c_str(), &a6) != 1) return false;
  } else {
    const std::size_t colon = host.find(':');
    name = host.substr(0, colon);
    if (colon != std::string::npos) p = host.substr(colon + 1);
    in_addr a4{};
    if (name != "localhost" && inet_pton(AF_INET, name.c_str(), &a4) != 1) return false;
  }
  return (p.empty() ? std::string("80") : p) == std::to_string(port);
}

}  // namespace

Server::Server(ServerConfig c) : c_(std::move(c)) {
  if (c_.token.empty()) c_.token = RandomToken();
  if (c_.port < 0 || c_.port > 65535) {
    throw core::InputError("--http: port " + std::to_string(c_.port) +
                           " is outside 0..65535 (0 picks a free port)");
  }
  static const unsigned features = mg_init_library(MG_FEATURES_WEBSOCKET);
  if ((features & MG_FEATURES_WEBSOCKET) == 0) {
    throw std::runtime_error("this civetweb was built without WebSocket support");
  }
}

Server::~Server() { Stop(); }

void Server::Get(const std::string& path, Handler h) {
  auto r = std::make_unique<Route>();
  r->kind = Route::Kind::kGet;
  r->path = path;
  r->handler = std::move(h);
  routes_.push_back(std::move(r));
}

void Server::Post(const std::string& path, Handler h) {
  auto r = std::make_unique<Route>();
  r->kind = Route::Kind::kPost;
  r->path = path;
  r->handler = std::move(h);
  routes_.push_back(std::move(r));
}

void Server::Asset(const std::string& path, std::string content_type, std::string content) {
  auto r = std::make_unique<Route>();
  r->kind = Route::Kind::kAsset;
  r->path = path;
  r->content_type = std::move(content_type);
  r->content = std::move(content);
  routes_.push_back(std::move(r));
}

void Server::Directory(const std::string& prefix, const std::string& dir, bool needs_token) {
  auto r = std::make_unique<Route>();
  r->kind = Route::Kind::kDirectory;
  r->path = prefix;
  r->dir = dir;
  r->needs_token = needs_token;
  routes_.push_back(std::move(r));
}

Channel& Server::WebSocket(const std::string& path, std::size_t capacity) {
  auto ch = std::make_unique<Channel>(capacity);
  Channel& ref = *ch;
  channels_[path] = std::move(ch);
  auto r = std::make_unique<Route>();
  r->kind = Route::Kind::kWebSocket;
  r->path = path;
  r->channel = &ref;
  routes_.push_back(std::move(r));
  return ref;
}

void CheckCanListen(const std::string& bind, int port) {
  if (port == 0) return;
  const std::string where = bind + ":" + std::to_string(port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, bind.c_str(), &addr.sin_addr) != 1) return;  // civetweb decides
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw core::InputError("--http: cannot listen on " + where + ": no socket");
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // as civetweb binds
  const int rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int err = errno;
  close(fd);
  if (rc != 0) {
    throw core::InputError("--http: cannot listen on " + where + ": " + std::strerror(err));
  }
}

void Server::Start() {
  const std::string listen = c_.bind + ":" + std::to_string(c_.port);
  const std::string threads = std::to_string(c_.threads);
  const std::string request_timeout = std::to_string(c_.request_timeout_ms);
  const std::string keep_alive_timeout = std::to_string(c_.keep_alive_timeout_ms);
  const char* options[] = {"listening_ports",
                           listen.c_str(),
                           "num_threads",
                           threads.c_str(),
                           "enable_directory_listing",
                           "no",
                           "request_timeout_ms",
                           request_timeout.c_str(),
                           "enable_keep_alive",
                           "no",
                           "keep_alive_timeout_ms",
                           keep_alive_timeout.c_str(),
                           "websocket_timeout_ms",
                           "3600000",
                           nullptr};
  mg_callbacks cb;
  std::memset(&cb, 0, sizeof cb);
  cb.log_message = [](const mg_connection*, const char*) { return 1; };  // we report ourselves
  cb.init_connection = [](const mg_connection* conn, void** data) {
    *data = nullptr;
    try {
      static_cast<Server*>(mg_get_user_data(mg_get_context(conn)))->LimitClients();
    } catch (...) {
      // never throw into civetweb; the header timeout still bounds the connection
    }
    return 0;
  };
  char err[256] = {};
  mg_init_data init;
  std::memset(&init, 0, sizeof init);
  init.callbacks = &cb;
  init.user_data = this;
  init.configuration_options = options;
  mg_error_data ed;
  std::memset(&ed, 0, sizeof ed);
  ed.text = err;
  ed.text_buffer_size = sizeof err;
  ctx_ = mg_start2(&init, &ed);
  if (ctx_ == nullptr) {
    throw core::InputError("--http: cannot listen on " + listen + ": " +
                           (err[0] != 0 ? std::string(err) : std::string("unknown error")));
  }
  mg_server_port ports[4];
  const int n = mg_get_server_ports(ctx_, 4, ports);
  port_ = n > 0 ? ports[0].port : c_.port;
  for (auto& r : routes_) {
    r->server = this;
    if (r->kind == Route::Kind::kWebSocket) {
      mg_set_websocket_handler(ctx_, (r->path + "$").c_str(), OnWsConnect, OnWsReady, OnWsData,
                               OnWsClose, r.get());
    } else if (r->kind == Route::Kind::kDirectory) {
      mg_set_request_handler(ctx_, r->path.c_str(), OnRequest, r.get());
    } else {
      mg_set_request_handler(ctx_, (r->path + "$").c_str(), OnRequest, r.get());
    }
  }
}

void Server::Stop() {
  if (ctx_ != nullptr) {
    mg_stop(ctx_);  // closes every connection (the close callbacks run) and joins its threads
    ctx_ = nullptr;
  }
  for (auto& [path, ch] : channels_) ch->Stop();
}

std::string Server::Url(const std::string& path) const {
  const std::string host = c_.bind == "0.0.0.0" ? "127.0.0.1" : c_.bind;
  return "http://" + host + ":" + std::to_string(port_) + path + "?token=" + c_.token;
}

bool Server::TokenOk(const std::string& given) const noexcept {
  const std::string& t = c_.token;
  unsigned diff = given.size() == t.size() ? 0u : 1u;
  for (std::size_t i = 0; i < t.size(); ++i) {
    diff |= static_cast<unsigned char>(t[i]) ^
            static_cast<unsigned char>(i < given.size() ? given[i] : '\0');
  }
  return diff == 0;
}

namespace {

std::string GivenToken(const mg_connection* conn, const std::string& query) {
  if (const char* header = mg_get_header(conn, "X-Token")) return header;
  Request q;
  q.query = query;
  return q.Query("token");
}

}  // namespace

int Server::ServeGuarded(mg_connection* conn, const Route& r) {
  try {
    return Serve(conn, r);
  } catch (const std::exception& e) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    Send(conn, Response::Error(500, std::string("the server failed on this request: ") + e.what()));
  } catch (...) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    Send(conn, Response::Error(500, "the server failed on this request"));
  }
  return 500;
}

int Server::Serve(mg_connection* conn, const Route& r) {
  const mg_request_info* ri = mg_get_request_info(conn);
  Request q;
  q.method = ri->request_method != nullptr ? ri->request_method : "";
  q.path = ri->local_uri != nullptr ? ri->local_uri : "";
  q.query = ri->query_string != nullptr ? ri->query_string : "";
  const bool get = q.method == "GET" || q.method == "HEAD";
  auto refuse = [&] {
    refused_.fetch_add(1, std::memory_order_relaxed);
    Send(conn, Response::Error(403,
                               "this needs the token printed at start-up (?token= or the "
                               "X-Token header)"));
    return 403;
  };
  switch (r.kind) {
    case Route::Kind::kAsset:
      if (!get) break;
      Send(conn, Response{200, r.content_type, r.content});
      return 200;
    case Route::Kind::kDirectory: {
      if (!get) break;
      if (r.needs_token && !TokenOk(GivenToken(conn, q.query))) return refuse();
      const std::string rel = q.path.substr(std::min(q.path.size(), r.path.size()));
      if (rel.empty() || rel.find("..") != std::string::npos || rel.front() == '/' ||
          rel.find('\0') != std::string::npos) {
        Send(conn, Response::Error(404, "no such file: " + q.path));
        return 404;
      }
      const std::string file = r.dir + "/" + rel;
      std::ifstream f(file, std::ios::binary);
      if (!f) {
        Send(conn, Response::Error(404, "no such file: " + q.path));
        return 404;
      }
      std::ostringstream s;
      s << f.rdbuf();
      Send(conn, Response{200, MimeType(file), s.str()});
      return 200;
    }
    case Route::Kind::kGet:
      if (!get) break;
      if (!TokenOk(GivenToken(conn, q.query))) return refuse();
      Send(conn, r.handler(q));
      return 200;
    case Route::Kind::kPost: {
      if (q.method != "POST") break;
      if (!TokenOk(GivenToken(conn, q.query))) return refuse();
      if (!ReadBody(conn, q.body)) {
        rejected_.fetch_add(1, std::memory_order_relaxed);
        Send(conn, Response::Error(413, "the request body exceeds 64 KiB"));
        return 413;
      }
      Send(conn, r.handler(q));
      return 200;
    }
    case Route::Kind::kWebSocket:
      break;
  }
  rejected_.fetch_add(1, std::memory_order_relaxed);
  Send(conn, Response::Error(405, q.method + " is not accepted at " + q.path));
  return 405;
}

bool Server::AcceptWebSocket(const mg_connection* conn) {
  const mg_request_info* ri = mg_get_request_info(conn);
  if (!TokenOk(GivenToken(conn, ri->query_string != nullptr ? ri->query_string : ""))) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // A browser always names the page's origin; it must be this server as the page was loaded
  // from it (a client that is not a browser sends none, and has shown the token).
  if (const char* origin = mg_get_header(conn, "Origin")) {
    const char* host = mg_get_header(conn, "Host");
    const std::string o = origin;
    if (host == nullptr || o != "http://" + std::string(host) || !OwnHost(host, port_)) {
      rejected_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  std::lock_guard<std::mutex> lock(limit_mu_);
  if (static_cast<int>(websockets_.size()) >= c_.max_websockets) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  websockets_.insert(conn);
  return true;
}

void Server::WebSocketClosed(const mg_connection* conn) {
  std::lock_guard<std::mutex> lock(limit_mu_);
  websockets_.erase(conn);
}

void Server::LimitClients() {
  if (c_.max_per_client <= 0) return;
  // civetweb names no address or descriptor before a request has been read (its request info
  // is empty in init_connection), and a connection that sends nothing never gets there: so
  // the limit is taken from the kernel's view of this port, every time a connection opens.
  std::lock_guard<std::mutex> lock(limit_mu_);
  std::map<std::string, std::vector<Accepted>> by_client;
  std::set<std::pair<int, std::string>> still_cut;
  for (Accepted& a : AcceptedSockets(port_)) {
    auto key = std::make_pair(a.fd, a.address + ":" + std::to_string(a.port));
    if (cut_.count(key) != 0) {  // closed by us already, civetweb has not noticed yet
      still_cut.insert(std::move(key));
      continue;
    }
    by_client[a.address].push_back(std::move(a));
  }
  cut_.swap(still_cut);
  static const char kBusy[] =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
      "Content-Length: 51\r\nConnection: close\r\n\r\n"
      "{\"error\":\"too many connections from this address\"}\n";
  for (auto& [address, open] : by_client) {
    if (static_cast<int>(open.size()) <= c_.max_per_client) continue;
    // Keep the oldest (a lower descriptor was opened earlier or reused first); close the rest
    // now, whether a worker holds them or they wait in civetweb's queue.
    std::sort(open.begin(), open.end(),
              [](const Accepted& x, const Accepted& y) { return x.fd < y.fd; });
    for (std::size_t k = static_cast<std::size_t>(c_.max_per_client); k < open.size(); ++k) {
      // Counted before the client can see the answer, so over_limit() never lags it.
      over_limit_.fetch_add(1, std::memory_order_relaxed);
      (void)!send(open[k].fd, kBusy, sizeof kBusy - 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      shutdown(open[k].fd, SHUT_RDWR);
      cut_.insert({open[k].fd, open[k].address + ":" + std::to_string(open[k].port)});
    }
  }
}

}  // namespace hvt::web
