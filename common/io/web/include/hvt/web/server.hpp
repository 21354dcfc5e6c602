#pragma once
/// hvt::web — the pages of a process, served by the process that owns the data: HTTP and
/// WebSocket through civetweb (Debian's libcivetweb), never hand-written HTTP parsing.
///
///  * Listens on 127.0.0.1 unless told otherwise (`--http-bind`); port 0 picks a free port.
///  * Every route with data needs the server's token (a random 128-bit hex string printed at
///    start-up in the URL), as `?token=` or the `X-Token` header: every Get and Post route and
///    every WebSocket (pages and directories stay public; a page shows nothing without the
///    token in its own URL, which its script passes on). A request without it gets 403 and is
///    counted: nobody else on the network can read or drive a person's haptic display.
///  * A WebSocket also needs an `Origin` (when the browser sends one) naming the served host
///    itself (`http://HOST:PORT` with HOST an IP literal or localhost, equal to the `Host`
///    header): another site's page cannot open it. At most `max_websockets` are open at once;
///    more are refused.
///  * Every answer is written by one code path: strings from outside go through web::Dump
///    (json.hpp; invalid UTF-8 becomes U+FFFD) and a handler that throws is answered 500 with a
///    JSON error, the process lives.
///  * Holding connections cannot take the server away: a request's headers must arrive within
///    `request_timeout_ms`; one source address holds at most `max_per_client` connections (more
///    are answered 503 and closed as they arrive, before a worker waits on them); `threads`
///    workers exceed what the limits let clients hold, so a command is still served.
///  * A WebSocket channel is one-way (server → browsers). Producers (DDS receive threads)
///    only append to a bounded queue that drops its oldest frame when full; one sender thread
///    per channel writes to the browsers, so a slow browser never blocks a producer.
///  * Static files come from directories the process names (Debian's /usr/share/javascript),
///    with paths outside them refused; assets compiled into the binary are served as given.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

struct mg_context;
struct mg_connection;

namespace hvt::web {

struct ServerConfig {
  std::string bind = "127.0.0.1";
  int port = 0;       ///< 0: a free port (see Server::port())
  std::string token;  ///< empty: a fresh random one
  /// civetweb worker threads: every connection holds one while its headers arrive, every
  /// WebSocket holds one while open.
  int threads = 64;
  int max_per_client = 16;          ///< connections at once from one source address
  int max_websockets = 4;           ///< WebSockets open at once (all channels)
  int request_timeout_ms = 2000;    ///< a request's headers and body must arrive within this
  int keep_alive_timeout_ms = 500;  ///< (keep-alive is off: every answer closes)
};

struct Request {
  std::string method, path, query, body;
  /// The value of a query variable, "" if absent.
  std::string Query(const std::string& name) const;
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  static Response Json(const std::string& body, int status = 200);
  static Response Error(int status, const std::string& message);  ///< {"error": message}
};

using Handler = std::function<Response(const Request&)>;

/// One-way WebSocket broadcast with a bounded, drop-oldest queue.
class Channel {
 public:
  explicit Channel(std::size_t capacity = 64);
  ~Channel();
  /// Never blocks on a browser (a short lock on the queue only). Drops the oldest frame when
  /// the queue is full (plots want the newest).
  void Push(std::string frame);
  std::size_t clients() const;
  uint64_t sent() const noexcept { return sent_.load(); }
  uint64_t dropped() const noexcept { return dropped_.load(); }
  /// Called (on the sender thread) for every browser that connects, to send it what it needs
  /// first (say, the meshes).
  void OnConnect(std::function<std::string()> first_frame) { first_ = std::move(first_frame); }
  // civetweb's callbacks (internal).
  void Add(mg_connection* c);
  void Remove(const mg_connection* c);

 private:
  friend class Server;
  void Run();
  void Stop();
  std::size_t capacity_;
  std::mutex qmu_;  // the queue (producers, the sender)
  std::condition_variable cv_;
  std::deque<std::string> queue_;
  bool wake_ = false, stop_ = false;
  std::mutex cmu_;  // the browsers (civetweb's threads, the sender while it writes)
  std::set<mg_connection*> clients_, fresh_;
  std::atomic<std::size_t> listeners_{0};
  std::function<std::string()> first_;
  std::atomic<uint64_t> sent_{0}, dropped_{0};
  std::thread sender_;
};

class Server {
 public:
  explicit Server(ServerConfig c);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Routes (before Start). Both check the token before the handler runs.
  void Get(const std::string& path, Handler h);
  void Post(const std::string& path, Handler h);
  /// A compiled-in asset at `path`.
  void Asset(const std::string& path, std::string content_type, std::string content);
  /// Files under `dir` at URL prefix `prefix` (e.g. "/js/three/" → /usr/share/javascript/three).
  /// With `needs_token`, a file is only served with the token (data, not a library).
  void Directory(const std::string& prefix, const std::string& dir, bool needs_token = false);
  /// A WebSocket at `path` (owned by the server).
  Channel& WebSocket(const std::string& path, std::size_t capacity = 64);

  /// Opens the port. Throws core::InputError naming the address when it cannot listen.
  void Start();
  void Stop();
  int port() const noexcept { return port_; }
  const std::string& token() const noexcept { return c_.token; }
  /// http://bind:port/path?token=… (the URL a person opens).
  std::string Url(const std::string& path = "/") const;
  /// Requests refused for want of the token (403).
  uint64_t refused() const noexcept { return refused_.load(); }
  /// Requests refused otherwise by the server (405 wrong method, 413 body over 64 KiB, a
  /// WebSocket with a foreign Origin or over the limit, 500 a handler that threw).
  uint64_t rejected() const noexcept { return rejected_.load(); }
  /// Connections closed at once because their source address held max_per_client already.
  uint64_t over_limit() const noexcept { return over_limit_.load(); }
  /// Does `given` equal the token (constant time)?
  bool TokenOk(const std::string& given) const noexcept;

  // civetweb callbacks (internal).
  struct Route;
  int Serve(mg_connection* conn, const Route& r);
  int ServeGuarded(mg_connection* conn, const Route& r);
  bool AcceptWebSocket(const mg_connection* conn);
  void WebSocketClosed(const mg_connection* conn);
  void LimitClients();

 private:
  ServerConfig c_;
  mg_context* ctx_ = nullptr;
  int port_ = 0;
  std::vector<std::unique_ptr<Route>> routes_;
  std::map<std::string, std::unique_ptr<Channel>> channels_;
  std::atomic<uint64_t> refused_{0}, rejected_{0}, over_limit_{0};
  std::mutex limit_mu_;                        // the two below (civetweb's threads)
  std::set<std::pair<int, std::string>> cut_;  // sockets closed over the limit (fd, peer)
  std::set<const mg_connection*> websockets_;  // accepted, not yet closed
};

/// Throws core::InputError ("--http: cannot listen on ADDR:PORT: reason") when `bind:port`
/// cannot be bound now (port in use, address not on this host). A process calls it before it
/// starts anything else, so a busy port is one line and exit 2, with nothing printed before.
/// Port 0 and a bind address that is not IPv4 (civetweb decides at Start) pass.
void CheckCanListen(const std::string& bind, int port);

/// A fresh random token (32 hex digits from /dev/urandom).
std::string RandomToken();
/// The MIME type of a file name by its extension ("application/octet-stream" if unknown).
const char* MimeType(const std::string& path);

}  // namespace hvt::web
