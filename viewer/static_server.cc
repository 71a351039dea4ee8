#include "viewer/static_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

std::string PercentDecode(const std::string& text, bool* ok) {
  std::string out;
  *ok = true;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size() ||
        !isxdigit(static_cast<unsigned char>(text[i + 1])) ||
        !isxdigit(static_cast<unsigned char>(text[i + 2]))) {
      *ok = false;
      return "";
    }
    out += static_cast<char>(std::stoi(text.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  return out;
}

void SendAll(int fd, const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n =
        ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;  // the browser went away
    sent += static_cast<size_t>(n);
  }
}

void Respond(int fd, int code, const std::string& reason,
             const std::string& type, const std::string& body, bool head) {
  std::string response =
      "HTTP/1.0 " + std::to_string(code) + " " + reason +
      "\r\nContent-Type: " + type +
      "\r\nContent-Length: " + std::to_string(body.size()) +
      "\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n";
  if (!head) response += body;
  SendAll(fd, response);
}

void HandleConnection(int fd, const fs::path& root) {
  std::string request;
  char buffer[4096];
  while (request.find("\r\n\r\n") == std::string::npos &&
         request.size() < 16384) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) return;
    const ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) return;
    request.append(buffer, static_cast<size_t>(n));
  }
  const size_t line_end = request.find("\r\n");
  const std::string line = request.substr(0, line_end);
  const size_t a = line.find(' ');
  const size_t b = a == std::string::npos ? a : line.find(' ', a + 1);
  if (b == std::string::npos) {
    Respond(fd, 400, "Bad Request", "text/plain", "bad request\n", false);
    return;
  }
  const std::string method = line.substr(0, a);
  const std::string target = line.substr(a + 1, b - a - 1);
  if (method != "GET" && method != "HEAD") {
    Respond(fd, 405, "Method Not Allowed", "text/plain", "GET only\n", false);
    return;
  }
  const bool head = method == "HEAD";
  const fs::path file = ResolveRequestPath(root, target);
  if (file.empty()) {
    Respond(fd, 404, "Not Found", "text/plain", "not found\n", head);
    return;
  }
  std::ifstream in(file, std::ios::binary);
  const std::string body((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    Respond(fd, 500, "Internal Server Error", "text/plain", "unreadable\n",
            head);
    return;
  }
  Respond(fd, 200, "OK", ContentTypeFor(file), body, head);
}

}  // namespace

bool StaticServerOptions::Check(std::string* error) const {
  if (port < 0 || port > 65535) {
    *error = "port = " + std::to_string(port) + ": use 0..65535 (0: any free)";
    return false;
  }
  in_addr parsed{};
  if (::inet_pton(AF_INET, address.c_str(), &parsed) != 1) {
    *error = "address = " + address + ": not an IPv4 address (e.g. 127.0.0.1)";
    return false;
  }
  return true;
}

fs::path ResolveRequestPath(const fs::path& root,
                            const std::string& request_path) {
  std::string path = request_path.substr(0, request_path.find_first_of("?#"));
  bool ok = true;
  path = PercentDecode(path, &ok);
  if (!ok || path.empty() || path[0] != '/' ||
      path.find('\0') != std::string::npos)
    return {};
  // Refuse any ".." component rather than trying to normalise it.
  const fs::path relative = fs::path(path.substr(1)).lexically_normal();
  for (const fs::path& part : relative)
    if (part == "..") return {};
  std::error_code ec;
  fs::path file = root / relative;
  if (fs::is_directory(file, ec)) file /= "index.html";
  if (!fs::is_regular_file(file, ec)) return {};
  // Symbolic links out of the root are refused too.
  const fs::path real_root = fs::canonical(root, ec);
  const fs::path real_file = fs::canonical(file, ec);
  if (ec) return {};
  const auto mismatch = std::mismatch(real_root.begin(), real_root.end(),
                                      real_file.begin(), real_file.end());
  if (mismatch.first != real_root.end()) return {};
  return real_file;
}

std::string ContentTypeFor(const fs::path& path) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript"},
      {".css", "text/css"},
      {".json", "application/json"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".svg", "image/svg+xml"},
      {".glb", "model/gltf-binary"},
      {".ply", "application/octet-stream"},
      {".txt", "text/plain; charset=utf-8"}};
  const auto it = types.find(path.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

StaticServer::StaticServer(const fs::path& root,
                           const StaticServerOptions& options)
    : root_(root), address_(options.address) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("view: " + error);
  std::error_code ec;
  Require<FileError>(
      fs::is_directory(root, ec), root.string(),
      ": no such folder; run `ento3d report` (or `ento3d run`) first");
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  Require(fd_ >= 0, "view: cannot create a socket: ", std::strerror(errno));
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(options.port));
  ::inet_pton(AF_INET, options.address.c_str(), &addr.sin_addr);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::listen(fd_, 16) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw Error(StrCat("view: cannot listen on ", options.address, ":",
                       options.port, " (", why,
                       "); give another --port, or 0 for any free one"));
  }
  socklen_t length = sizeof(addr);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &length);
  port_ = ntohs(addr.sin_port);
}

StaticServer::~StaticServer() {
  if (fd_ >= 0) ::close(fd_);
}

std::string StaticServer::Url() const {
  return "http://" + address_ + ":" + std::to_string(port_) + "/";
}

bool StaticServer::ServeOne(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return false;
  const int client = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (client < 0) return false;
  HandleConnection(client, root_);
  ::close(client);
  return true;
}

void StaticServer::Serve(const std::atomic<bool>& stop) {
  while (!stop.load()) ServeOne(200);
}

}  // namespace ento3d
