// The web servers' request path and the DDS strings that reach their JSON (fuzz_entries.hpp).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "console_app.hpp"
#include "console_web.hpp"
#include "fuzz_entries.hpp"
#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"
#include "hvt/transport/transport.hpp"
#include "hvt/web/json.hpp"
#include "hvt/web/server.hpp"
#include "vr_web.hpp"

namespace hvt::fuzz {
namespace {

// The trainer console's own routes (ConsoleWeb on an in-process bus) on a real port.
struct Console {
  std::unique_ptr<transport::Participant> participant;
  std::ostringstream out;
  std::unique_ptr<console::ConsoleApp> app;
  std::unique_ptr<web::Server> server;
  std::unique_ptr<console::ConsoleWeb> web;
  Console() {
    transport::TransportConfig tc;
    tc.vendor = transport::Vendor::kInProcess;
    tc.participant_name = "fuzz_console";
    participant = transport::CreateParticipant(tc);
    app = std::make_unique<console::ConsoleApp>(console::ConsoleConfig{}, *participant, out);
    web::ServerConfig sc;
    sc.token = "fuzztoken";
    sc.request_timeout_ms = 200;  // a truncated request costs at most this
    server = std::make_unique<web::Server>(sc);
    web = std::make_unique<console::ConsoleWeb>(console::WebConfig{}, *app, *server);
    server->Start();
  }
};

Console& TheConsole() {
  static Console* c = new Console();  // lives to the end of the process (civetweb's threads)
  return *c;
}

int Connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  HVT_DEMAND(fd >= 0, "no socket");
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  HVT_DEMAND(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0,
             "the console's web server stopped accepting connections");
  return fd;
}

// Sends `bytes`, half-closes, reads the answer until the server closes.
std::string Exchange(int port, const std::string& bytes) {
  const int fd = Connect(port);
  (void)!send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  shutdown(fd, SHUT_WR);
  std::string r;
  char buf[4096];
  for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;)
    r.append(buf, static_cast<std::size_t>(n));
  close(fd);
  return r;
}

std::string Frame(uint8_t opcode, const std::string& payload) {
  std::string f(1, static_cast<char>(0x80 | (opcode & 0x0f)));
  const std::size_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(0x80 | n);
  } else {
    f += static_cast<char>(0x80 | 126);
    f += static_cast<char>((n >> 8) & 0xff);
    f += static_cast<char>(n & 0xff);
  }
  const char mask[4] = {0x12, 0x34, 0x56, 0x78};
  f.append(mask, 4);
  for (std::size_t i = 0; i < n; ++i) f += static_cast<char>(payload[i] ^ mask[i % 4]);
  return f;
}

}  // namespace

int FuzzWebRequest(const uint8_t* data, std::size_t size) {
  Console& c = TheConsole();
  const int port = c.server->port();
  const uint8_t mode = size > 0 ? data[0] % 6 : 0;
  std::string rest(reinterpret_cast<const char*>(data) + (size > 0 ? 1 : 0),
                   size > 0 ? size - 1 : 0);
  if (rest.size() > 65535) rest.resize(65535);
  const std::string token = c.server->token();
  std::string request;
  switch (mode) {
    case 0:  // raw bytes as they come
      request = rest;
      break;
    case 1:  // the bytes as the path and query, with and without the token
      request = "GET " + rest + (rest.size() % 2 ? "&token=" + token : "") +
                " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
      break;
    case 2:  // the bytes as a command
      request = "POST /api/command?token=" + token +
                " HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(rest.size()) +
                "\r\n\r\n" + rest;
      break;
    case 3:  // the bytes as headers of an authorised state request
      request = "GET /api/state?token=" + token + " HTTP/1.1\r\n" + rest + "\r\n\r\n";
      break;
    case 4:  // a WebSocket with the token, the bytes as its frames (split at every 0xff)
    case 5: {
      request = "GET /ws?token=" + token + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
                "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
      if (mode == 4) {
        std::size_t from = 0;
        for (std::size_t i = 0; i <= rest.size(); ++i) {
          if (i == rest.size() || static_cast<uint8_t>(rest[i]) == 0xff) {
            const std::string part = rest.substr(from, i - from);
            request += Frame(part.empty() ? 1 : static_cast<uint8_t>(part[0]), part);
            from = i + 1;
          }
        }
        request += Frame(8, "");  // close
      } else {
        request += rest;  // raw bytes after the handshake
      }
      break;
    }
  }
  const std::string answer = Exchange(port, request);
  // Whatever the server answered with a body is JSON that parses, or a page/asset.
  const std::size_t head = answer.find("\r\n\r\n");
  if (head != std::string::npos && answer.find("Content-Type: application/json") < head) {
    const std::string body = answer.substr(head + 4);
    HVT_DEMAND(nlohmann::json::accept(body),
               "a JSON answer that does not parse: " + web::Printable(body));
  }
  // The server lives and answers the dashboard.
  const std::string state =
      Exchange(port, "GET /api/state?token=" + token + " HTTP/1.1\r\nHost: x\r\n\r\n");
  HVT_DEMAND(state.rfind("HTTP/1.1 200", 0) == 0,
             "the dashboard's state is not served after a request: " + web::Printable(state));
  HVT_DEMAND(nlohmann::json::accept(state.substr(state.find("\r\n\r\n") + 4)),
             "the state is not JSON");
  return answer.rfind("HTTP/1.1 2", 0) == 0 || answer.rfind("HTTP/1.1 101", 0) == 0 ? 0 : 1;
}

namespace {

template <std::size_t N>
void Fill(std::array<char, N>& a, const uint8_t*& p, const uint8_t* end) {
  // A length byte then that many name bytes (no NUL needed: the array may be full).
  std::size_t n = p < end ? *p++ : 0;
  n = n % (N + 1);
  a.fill(0);
  for (std::size_t i = 0; i < n && p < end; ++i) a[i] = static_cast<char>(*p++);
}

double Number(const uint8_t*& p, const uint8_t* end) {
  double v = 0.0;
  if (end - p >= 8) {
    std::memcpy(&v, p, 8);
    p += 8;
  }
  return v;
}

void DemandJson(const std::string& text, const char* what) {
  HVT_DEMAND(nlohmann::json::accept(text),
             std::string(what) + " is not JSON: " + web::Printable(text));
}

}  // namespace

int FuzzWebDdsStrings(const uint8_t* data, std::size_t size) {
  const uint8_t* p = data;
  const uint8_t* end = data + size;
  core::HapticStateMsg s{};
  core::TrialEventMsg e{};
  core::TrialResultMsg r{};
  Fill(s.user_name, p, end);
  Fill(e.user_name, p, end);
  Fill(r.user_name, p, end);
  s.role = static_cast<core::WireRole>(p < end ? *p++ % 4 : 0);
  s.strategy = p < end ? *p++ : 0;
  e.kind = static_cast<core::TrialEventKind>(p < end ? *p++ : 0);
  s.progress = Number(p, end);
  s.indicator_force = Number(p, end);
  s.position[0] = Number(p, end);
  e.trial_time = Number(p, end);
  e.force = Number(p, end);
  r.skill_level = Number(p, end);
  r.distance = Number(p, end);

  const std::string name(core::TextView(s.user_name));
  std::map<std::string, console::UserSeen> users;
  console::UserSeen& u = users[name];
  u.name = name;
  u.role = s.role;
  u.vendor = s.strategy;
  u.latency_us = s.indicator_force;
  const std::string state = web::Dump(nlohmann::json{{"users", console::UsersJson(users)},
                                                     {"results", console::ResultsJson({r})},
                                                     {"events", console::EventsJson({e})}});
  DemandJson(state, "the console's state");
  const auto j = nlohmann::json::parse(state);
  for (const char* list : {"users", "results", "events"}) {
    for (const auto& item : j.at(list)) {
      const std::string shown = item.at(std::string(list) == "users" ? "name" : "user");
      for (char ch : shown) {
        HVT_DEMAND(web::NameByte(ch) || ch == '\\' || ch == '(' || ch == ')',
                   "a name shown with a byte outside [A-Za-z0-9_-\\\\]: " + web::Printable(shown));
      }
    }
  }
  const std::string frame = console::SampleFrame(s, 3, 0);
  if (!frame.empty()) DemandJson(frame, "the console's live frame");
  const std::string poses = vr::PosesFrame({s, s}, 1'000'000, 0);
  DemandJson(poses, "vr_server's pose frame");
  return web::ValidName(name) ? 0 : 1;
}

}  // namespace hvt::fuzz
