// hvt::web on a real socket: routes, the token on commands, directories without traversal,
// and the WebSocket channel (first frame, broadcast, drop-oldest) with civetweb's own client.
#include "hvt/web/server.hpp"

#include <civetweb.h>
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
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
  EXPECT_EQ(Get(s.port(), "/api/echo?x=7").body, "\"7\"");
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
  mg_connection* c = mg_connect_websocket_client("127.0.0.1", s.port(), 0, err, sizeof err, "/ws",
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
  mg_connection* c = mg_connect_websocket_client("127.0.0.1", s.port(), 0, err, sizeof err, "/ws",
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
    mg_connection* c = mg_connect_websocket_client("127.0.0.1", s.port(), 0, err, sizeof err, "/ws",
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

}  // namespace
