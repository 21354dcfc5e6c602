// hvt::web on a real socket: routes, the token on commands, directories without traversal,
// and the WebSocket channel (first frame, broadcast, drop-oldest) with civetweb's own client.
#include "hvt/web/server.hpp"

#include <arpa/inet.h>
#include <civetweb.h>
#include <dirent.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "hvt/core/error.hpp"

namespace {

using hvt::web::Request;
using hvt::web::Response;
using hvt::web::Server;
using hvt::web::ServerConfig;

struct Reply {
  int status = 0;
  std::string body;
};

Reply Http(int port, const std::string& request) {
  char err[256] = {};
  mg_connection* c = mg_download("127.0.0.1", port, 0, err, sizeof err, "%s", request.c_str());
  Reply r;
  if (c == nullptr) return r;
  r.status = mg_get_response_info(c)->status_code;
  char buf[4096];
  for (int n; (n = mg_read(c, buf, sizeof buf)) > 0;) r.body.append(buf, n);
  mg_close_connection(c);
  return r;
}

Reply Get(int port, const std::string& path) {
  return Http(port, "GET " + path + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
}

Reply Post(int port, const std::string& path, const std::string& body) {
  return Http(port, "POST " + path + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n" +
                        "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
}

TEST(WebServer, ServesRoutesAndRefusesCommandsWithoutTheToken) {
  ServerConfig c;
  c.token = "abc123";
  Server s(c);
  s.Asset("/", "text/html", "<p>hello</p>");
  s.Get("/api/echo", [](const Request& q) { return Response::Json("\"" + q.Query("x") + "\""); });
  std::string got;
  s.Post("/api/command", [&](const Request& q) {
    got = q.body;
    return Response::Json("{}");
  });
  s.Start();
  ASSERT_GT(s.port(), 0);
  EXPECT_EQ(s.Url("/"), "http://127.0.0.1:" + std::to_string(s.port()) + "/?token=abc123");
  EXPECT_EQ(Get(s.port(), "/").body, "<p>hello</p>");
  EXPECT_EQ(Get(s.port(), "/api/echo?x=7&token=abc123").body, "\"7\"");
  EXPECT_EQ(Get(s.port(), "/nothing").status, 404);

  const Reply no = Post(s.port(), "/api/command", "start");
  EXPECT_EQ(no.status, 403);
  EXPECT_NE(no.body.find("token"), std::string::npos);
  EXPECT_EQ(Post(s.port(), "/api/command?token=wrong", "start").status, 403);
  EXPECT_TRUE(got.empty()) << "a refused command reached the handler";
  EXPECT_EQ(s.refused(), 2u);
  EXPECT_EQ(Post(s.port(), "/api/command?token=abc123", "start 3").status, 200);
  EXPECT_EQ(got, "start 3");
  EXPECT_EQ(Post(s.port(), "/api/echo?token=abc123", "").status, 405) << "GET-only route";
}

TEST(WebServer, ServesADirectoryButNothingOutsideIt) {
  char tmpl[] = "/tmp/hvt_web_test.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::ofstream(dir + "/a.js") << "var a = 1;";
  Server s(ServerConfig{});
  s.Directory("/js/", dir);
  s.Start();
  const Reply ok = Get(s.port(), "/js/a.js");
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.body, "var a = 1;");
  EXPECT_EQ(Get(s.port(), "/js/../../etc/passwd").status, 404);
  EXPECT_EQ(Get(s.port(), "/js/%2e%2e/%2e%2e/etc/passwd").status, 404);
  EXPECT_EQ(Get(s.port(), "/js/missing.js").status, 404);
}

TEST(WebServer, ABusyPortIsNamedInTheError) {
  Server a(ServerConfig{});
  a.Start();
  ServerConfig c;
  c.port = a.port();
  Server b(c);
  try {
    b.Start();
    FAIL() << "two servers on one port";
  } catch (const hvt::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(a.port())), std::string::npos) << e.what();
  }
  ServerConfig bad;
  bad.port = 70000;
  EXPECT_THROW(Server{bad}, hvt::core::InputError);
  // The check a process runs before it starts anything else says the same.
  try {
    hvt::web::CheckCanListen("127.0.0.1", a.port());
    FAIL() << "a busy port passed the check";
  } catch (const hvt::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(a.port())),
              std::string::npos)
        << e.what();
  }
  a.Stop();
  EXPECT_NO_THROW(hvt::web::CheckCanListen("127.0.0.1", c.port)) << "free again after Stop";
  EXPECT_NO_THROW(hvt::web::CheckCanListen("127.0.0.1", 0));
}

std::string WsPath(const Server& s) { return "/ws?token=" + s.token(); }

struct WsClient {
  std::mutex mu;
  std::vector<std::string> frames;
  static int OnData(mg_connection*, int bits, char* data, size_t len, void* self) {
    auto* me = static_cast<WsClient*>(self);
    if ((bits & 0x0f) == MG_WEBSOCKET_OPCODE_TEXT) {
      std::lock_guard<std::mutex> lock(me->mu);
      me->frames.emplace_back(data, len);
    }
    return 1;
  }
  std::size_t Count() {
    std::lock_guard<std::mutex> lock(mu);
    return frames.size();
  }
};

TEST(WebServer, WebSocketSendsTheFirstFrameThenEveryPushedFrame) {
  Server s(ServerConfig{});
  auto& ch = s.WebSocket("/ws");
  ch.OnConnect([] { return std::string("first"); });
  s.Start();
  ch.Push("before anyone listens");  // dropped: nobody to send it to
  WsClient client;
  char err[256] = {};
  mg_connection* c =
      mg_connect_websocket_client("127.0.0.1", s.port(), 0, err, sizeof err, WsPath(s).c_str(),
                                  nullptr, WsClient::OnData, nullptr, &client);
  ASSERT_NE(c, nullptr) << err;
  for (int i = 0; i < 200 && client.Count() < 1; ++i) usleep(10'000);
  ASSERT_EQ(client.Count(), 1u);
  for (int i = 0; i < 10; ++i) ch.Push("frame " + std::to_string(i));
  for (int i = 0; i < 200 && client.Count() < 11; ++i) usleep(10'000);
  ASSERT_EQ(client.Count(), 11u);
  {
    std::lock_guard<std::mutex> lock(client.mu);
    EXPECT_EQ(client.frames[0], "first");
    EXPECT_EQ(client.frames[1], "frame 0");
    EXPECT_EQ(client.frames[10], "frame 9");
  }
  EXPECT_EQ(ch.clients(), 1u);
  mg_close_connection(c);
  for (int i = 0; i < 200 && ch.clients() > 0; ++i) usleep(10'000);
  EXPECT_EQ(ch.clients(), 0u);
}

TEST(WebServer, AFullChannelDropsTheOldestFrameAndNeverBlocksTheProducer) {
  Server s(ServerConfig{});
  auto& ch = s.WebSocket("/ws", 4);
  s.Start();
  WsClient client;
  char err[256] = {};
  mg_connection* c =
      mg_connect_websocket_client("127.0.0.1", s.port(), 0, err, sizeof err, WsPath(s).c_str(),
                                  nullptr, WsClient::OnData, nullptr, &client);
  ASSERT_NE(c, nullptr) << err;
  for (int i = 0; i < 200 && ch.clients() < 1; ++i) usleep(10'000);
  // 100 000 frames pushed as fast as a DDS thread could: the producer is never held up by the
  // browser, and what cannot be sent in time is dropped (oldest first) and counted.
  const std::string big(2000, 'x');
  for (int i = 0; i < 100000; ++i) ch.Push(big);
  ch.Push("last");
  for (int i = 0; i < 300; ++i) {
    {
      std::lock_guard<std::mutex> lock(client.mu);
      if (!client.frames.empty() && client.frames.back() == "last") break;
    }
    usleep(10'000);
  }
  std::lock_guard<std::mutex> lock(client.mu);
  ASSERT_FALSE(client.frames.empty());
  EXPECT_EQ(client.frames.back(), "last") << "the newest frame always arrives";
  EXPECT_EQ(ch.sent() + ch.dropped(), 100001u);
  EXPECT_GT(ch.dropped(), 0u);
  mg_close_connection(c);
}

std::size_t Threads() {
  std::size_t n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (const dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

long RssKiB() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

TEST(WebServer, AHundredBrowsersComingAndGoingLeaveNoThreadsOrMemoryBehind) {
  Server s(ServerConfig{});
  auto& ch = s.WebSocket("/ws");
  ch.OnConnect([] { return std::string(1000, 'm'); });
  s.Start();
  auto cycle = [&] {
    WsClient client;
    char err[256] = {};
    mg_connection* c =
        mg_connect_websocket_client("127.0.0.1", s.port(), 0, err, sizeof err, WsPath(s).c_str(),
                                    nullptr, WsClient::OnData, nullptr, &client);
    ASSERT_NE(c, nullptr) << err;
    // A browser that sends garbage (and a frame larger than any command) is ignored.
    const std::string junk(70000, '\x7f');
    mg_websocket_client_write(c, MG_WEBSOCKET_OPCODE_BINARY, junk.data(), junk.size());
    for (int i = 0; i < 200 && client.Count() < 1; ++i) usleep(5'000);
    ch.Push("frame");
    mg_close_connection(c);
    for (int i = 0; i < 400 && ch.clients() > 0; ++i) usleep(5'000);
  };
  for (int i = 0; i < 10; ++i) cycle();  // warm: civetweb's worker threads exist now
  const std::size_t threads = Threads();
  const long rss = RssKiB();
  for (int i = 0; i < 100; ++i) cycle();
  EXPECT_EQ(ch.clients(), 0u);
  EXPECT_LE(Threads(), threads) << "threads grew with connections";
  EXPECT_LT(RssKiB() - rss, 4096) << "memory grew by more than 4 MiB over 100 connections";
}

// --- Hardening: every answer is JSON that parses, the token on every data route, the
// WebSocket's Origin, the limits on what connections can hold ---------------------------

/// A TCP connection from `from` (any 127.x.y.z on loopback) to 127.0.0.1:port; -1 if none.
int Connect(int port, const char* from = "127.0.0.1") {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  timeval tv{10, 0};  // a bound on every read: a test never hangs
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, from, &a.sin_addr);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  a.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

/// Writes `request`, reads until the server closes (or 10 s pass); the raw answer.
std::string Raw(int fd, const std::string& request, bool until_close = true) {
  (void)!send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string r;
  char buf[4096];
  for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;) {
    r.append(buf, static_cast<std::size_t>(n));
    if (!until_close && r.find("\r\n\r\n") != std::string::npos) break;
  }
  return r;
}

std::string RawOnce(int port, const std::string& request, const char* from = "127.0.0.1") {
  const int fd = Connect(port, from);
  if (fd < 0) return {};
  std::string r = Raw(fd, request);
  close(fd);
  return r;
}

int StatusOf(const std::string& raw) {
  return raw.rfind("HTTP/1.1 ", 0) == 0 ? std::atoi(raw.c_str() + 9) : 0;
}

std::string BodyOf(const std::string& raw) {
  const std::size_t p = raw.find("\r\n\r\n");
  return p == std::string::npos ? std::string() : raw.substr(p + 4);
}

TEST(WebServer, AnInvalidUtf8PathGetsAJsonErrorAndTheServerLives) {
  char tmpl[] = "/tmp/hvt_web_test.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::ofstream(dir + "/a.js") << "var a = 1;";
  ServerConfig c;
  c.token = "t0k";
  Server s(c);
  s.Directory("/js/three/", dir);
  s.Get("/api/echo", [](const Request& q) {
    return Response::Error(400, "echo " + q.Query("x"));  // the query's bytes, as given
  });
  s.Post("/api/command", [](const Request& q) { return Response::Error(400, "no " + q.body); });
  s.Start();
  for (const char* path :
       {"/js/three/%ff", "/js/three/%c3%28", "/js/three/a%ed%a0%80b", "/js/three/%fe%ff%00x"}) {
    const Reply r = Get(s.port(), path);
    EXPECT_EQ(r.status, 404) << path;
    const auto j = nlohmann::json::parse(r.body);  // throws (fails the test) if not JSON
    EXPECT_NE(j.at("error").get<std::string>().find("\xef\xbf\xbd"), std::string::npos)
        << "the invalid byte is shown as U+FFFD: " << r.body;
  }
  const Reply q = Get(s.port(), "/api/echo?token=t0k&x=%ff%fe");
  EXPECT_EQ(q.status, 400);
  EXPECT_TRUE(nlohmann::json::accept(q.body)) << q.body;
  const Reply b = Post(s.port(), "/api/command?token=t0k", "\xff\xfe start");
  EXPECT_EQ(b.status, 400);
  EXPECT_TRUE(nlohmann::json::accept(b.body)) << b.body;
  EXPECT_EQ(Get(s.port(), "/js/three/a.js").body, "var a = 1;") << "still serving";
}

TEST(WebServer, AHandlerThatThrowsIsAnswered500AndTheServerLives) {
  ServerConfig c;
  c.token = "t0k";
  Server s(c);
  s.Get("/api/boom", [](const Request&) -> Response { throw std::runtime_error("boom \xff"); });
  s.Get("/api/dump", [](const Request&) {
    // A handler that dumps invalid UTF-8 the plain way throws nlohmann's type_error 316.
    return Response::Json(nlohmann::json{{"x", "\xff"}}.dump());
  });
  s.Post("/api/int", [](const Request&) -> Response { throw 7; });
  s.Get("/api/ok", [](const Request&) { return Response::Json("{}"); });
  s.Start();
  for (const char* path : {"/api/boom?token=t0k", "/api/dump?token=t0k"}) {
    const Reply r = Get(s.port(), path);
    EXPECT_EQ(r.status, 500) << path;
    EXPECT_TRUE(nlohmann::json::accept(r.body)) << r.body;
  }
  EXPECT_EQ(Post(s.port(), "/api/int?token=t0k", "").status, 500);
  EXPECT_EQ(Get(s.port(), "/api/ok?token=t0k").status, 200) << "still serving";
  EXPECT_EQ(s.rejected(), 3u);
}

TEST(WebServer, EveryApiRouteAndDataDirectoryNeedsTheToken) {
  char tmpl[] = "/tmp/hvt_web_test.XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::ofstream(dir + "/p.svg") << "<svg/>";
  ServerConfig c;
  c.token = "0123456789abcdef0123456789abcdef";
  Server s(c);
  s.Asset("/", "text/html", "<p>page</p>");
  s.Directory("/lib/", dir);
  s.Directory("/feedback/", dir, true);
  s.Get("/api/state", [](const Request&) { return Response::Json("{\"secret\":1}"); });
  s.Start();
  EXPECT_EQ(Get(s.port(), "/").status, 200) << "the page is public (it shows nothing alone)";
  EXPECT_EQ(Get(s.port(), "/lib/p.svg").status, 200) << "a library directory is public";
  for (const char* path : {"/api/state", "/api/state?token=", "/api/state?token=0123",
                           "/api/state?token=0123456789abcdef0123456789abcdeF", "/feedback/p.svg",
                           "/feedback/p.svg?token=x"}) {
    const Reply r = Get(s.port(), path);
    EXPECT_EQ(r.status, 403) << path;
    EXPECT_EQ(r.body.find("secret"), std::string::npos);
  }
  EXPECT_EQ(Get(s.port(), "/api/state?token=" + c.token).body, "{\"secret\":1}");
  EXPECT_EQ(Get(s.port(), "/feedback/p.svg?token=" + c.token).body, "<svg/>");
  const std::string raw =
      RawOnce(s.port(), "GET /api/state HTTP/1.1\r\nHost: x\r\nX-Token: " + c.token +
                            "\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(raw), 200) << "the X-Token header is the token too";
  EXPECT_EQ(s.refused(), 6u);
}

/// A WebSocket handshake by hand (to set Origin and Host as another site's page would).
std::string Handshake(int fd, const std::string& path, const std::string& host,
                      const std::string& origin) {
  std::string req = "GET " + path + " HTTP/1.1\r\nHost: " + host +
                    "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n";
  if (!origin.empty()) req += "Origin: " + origin + "\r\n";
  return Raw(fd, req + "\r\n", false);
}

TEST(WebServer, AWebSocketNeedsTheTokenAndThisServersOwnOrigin) {
  ServerConfig c;
  c.token = "t0k";
  Server s(c);
  s.WebSocket("/ws");
  s.Start();
  const std::string self = "127.0.0.1:" + std::to_string(s.port());
  struct Case {
    std::string path, host, origin;
    bool accepted;
  };
  const Case cases[] = {
      {"/ws?token=t0k", self, "http://" + self, true},
      {"/ws?token=t0k", self, "", true},  // not a browser: no Origin, but the token
      {"/ws?token=t0k", "localhost:" + std::to_string(s.port()),
       "http://localhost:" + std::to_string(s.port()), true},
      {"/ws", self, "http://" + self, false},
      {"/ws?token=bad", self, "http://" + self, false},
      {"/ws?token=t0k", self, "http://evil.example", false},
      {"/ws?token=t0k", self, "http://" + self + ".evil.example", false},
      {"/ws?token=t0k", self, "null", false},
      // DNS rebinding: the attacker's name in both Host and Origin.
      {"/ws?token=t0k", "evil.example:" + std::to_string(s.port()),
       "http://evil.example:" + std::to_string(s.port()), false},
      {"/ws?token=t0k", "127.0.0.1:1", "http://127.0.0.1:1", false},
  };
  for (const Case& k : cases) {
    const int fd = Connect(s.port());
    ASSERT_GE(fd, 0);
    const std::string r = Handshake(fd, k.path, k.host, k.origin);
    EXPECT_EQ(StatusOf(r) == 101, k.accepted)
        << k.path << " Host " << k.host << " Origin " << k.origin << ": " << r;
    close(fd);
  }
}

TEST(WebServer, WebSocketsOverTheLimitAreRefusedUntilOneCloses) {
  ServerConfig c;
  c.token = "t0k";
  c.max_websockets = 2;
  Server s(c);
  auto& ch = s.WebSocket("/ws");
  s.Start();
  const std::string self = "127.0.0.1:" + std::to_string(s.port());
  auto open = [&] {
    const int fd = Connect(s.port());
    const bool ok = StatusOf(Handshake(fd, "/ws?token=t0k", self, "http://" + self)) == 101;
    return std::make_pair(fd, ok);
  };
  const auto a = open(), b = open(), extra = open();
  EXPECT_TRUE(a.second);
  EXPECT_TRUE(b.second);
  EXPECT_FALSE(extra.second) << "a third WebSocket over the limit of 2";
  close(extra.first);
  close(a.first);
  // civetweb notices the close on its next read of that connection.
  for (int i = 0; i < 500 && ch.clients() > 1; ++i) usleep(10'000);
  ASSERT_EQ(ch.clients(), 1u);
  const auto again = open();
  EXPECT_TRUE(again.second) << "a slot is free again";
  close(again.first);
  close(b.first);
}

TEST(WebServer, OneAddressHoldsAtMostItsLimitAndOthersAreStillServed) {
  ServerConfig c;
  c.token = "t0k";
  c.max_per_client = 3;
  Server s(c);
  s.Post("/api/command", [](const Request&) { return Response::Json("{\"ok\":true}"); });
  s.Start();
  // Three idle connections from 127.0.0.2 (no request yet) are held; a fourth is told so and
  // closed at once, long before the header timeout.
  std::vector<int> idle;
  for (int i = 0; i < 3; ++i) idle.push_back(Connect(s.port(), "127.0.0.2"));
  for (int fd : idle) ASSERT_GE(fd, 0);
  for (int i = 0; i < 500 && s.over_limit() == 0; ++i) {
    const std::string r = RawOnce(s.port(), "", "127.0.0.2");  // waits for the server's close
    if (StatusOf(r) == 503) {
      EXPECT_NE(BodyOf(r).find("too many connections"), std::string::npos) << r;
      break;
    }
    usleep(10'000);  // the held three may not all have reached a worker yet
  }
  EXPECT_GE(s.over_limit(), 1u);
  // The trainer at 127.0.0.1 is another client: its command is served.
  const std::string cmd =
      "POST /api/command?token=t0k HTTP/1.1\r\nHost: x\r\nContent-Length: "
      "4\r\nConnection: close\r\n\r\nstop";
  EXPECT_EQ(StatusOf(RawOnce(s.port(), cmd)), 200);
  for (int fd : idle) close(fd);
  // Once they close, 127.0.0.2 is served again.
  int status = 0;
  for (int i = 0; i < 500 && status != 200; ++i) {
    status = StatusOf(RawOnce(s.port(), cmd, "127.0.0.2"));
    if (status != 200) usleep(10'000);
  }
  EXPECT_EQ(status, 200);
}

TEST(WebServer, HeadersSentAByteAtATimeAreCutOffByTheRequestTimeout) {
  ServerConfig c;
  c.request_timeout_ms = 300;
  Server s(c);
  s.Asset("/", "text/html", "<p>page</p>");
  s.Start();
  const int fd = Connect(s.port());
  ASSERT_GE(fd, 0);
  timeval tv{0, 100'000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  // A request that never ends its headers: the server closes it although bytes keep coming.
  const std::string slow = "GET / HTTP/1.1\r\nX-Slow: " + std::string(1000, 'a');
  bool closed = false;
  for (std::size_t i = 0; i < slow.size() && !closed; ++i) {
    if (send(fd, &slow[i], 1, MSG_NOSIGNAL) != 1) {
      closed = true;
      break;
    }
    char b[256];
    const ssize_t n = recv(fd, b, sizeof b, 0);
    closed = n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) || n > 0;
  }
  close(fd);
  EXPECT_TRUE(closed) << "1000 header bytes at 10/s and the server still waited";
  EXPECT_EQ(Get(s.port(), "/").body, "<p>page</p>");
}

}  // namespace
