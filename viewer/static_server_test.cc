#include "viewer/static_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

// Sends a raw request to 127.0.0.1:port and returns the whole response.
std::string Fetch(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return "";
  }
  ::send(fd, request.data(), request.size(), 0);
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;)
    response.append(buffer, static_cast<size_t>(n));
  ::close(fd);
  return response;
}

std::string Get(StaticServer& server, const std::string& path) {
  std::string response;
  std::thread client([&] {
    response = Fetch(server.port(), "GET " + path + " HTTP/1.0\r\n\r\n");
  });
  server.ServeOne(5000);
  client.join();
  return response;
}

TEST(StaticServer, ServesFilesUnderTheRootOnLoopback) {
  const fs::path dir = testing::FreshTempDir("static_server");
  WriteFileAtomically(dir / "report" / "index.html", "<html>hello</html>");
  WriteFileAtomically(dir / "report" / "a b.json", "{}");
  WriteFileAtomically(dir / "secret.txt", "secret");
  StaticServerOptions options;
  options.port = 0;
  StaticServer server(dir / "report", options);
  EXPECT_GT(server.port(), 0);
  EXPECT_EQ(server.Url(),
            "http://127.0.0.1:" + std::to_string(server.port()) + "/");
  const std::string index = Get(server, "/");
  EXPECT_EQ(index.rfind("HTTP/1.0 200 OK\r\n", 0), 0u) << index;
  EXPECT_NE(index.find("text/html"), std::string::npos);
  EXPECT_NE(index.find("<html>hello</html>"), std::string::npos);
  EXPECT_NE(Get(server, "/a%20b.json?x=1").find("application/json"),
            std::string::npos);
  EXPECT_NE(Get(server, "/../secret.txt").find("404"), std::string::npos);
  EXPECT_NE(Get(server, "/%2e%2e/secret.txt").find("404"), std::string::npos);
  EXPECT_NE(Get(server, "/missing.html").find("404"), std::string::npos);
}

TEST(StaticServer, RefusesBadOptionsAndMissingFolders) {
  const fs::path dir = testing::FreshTempDir("static_server_bad");
  StaticServerOptions options;
  options.port = 70000;
  EXPECT_THROW(StaticServer(dir, options), OptionError);
  options.port = 0;
  options.address = "localhost:1";
  EXPECT_THROW(StaticServer(dir, options), OptionError);
  options.address = "127.0.0.1";
  EXPECT_THROW(StaticServer(dir / "none", options), FileError);
}

TEST(StaticServer, ResolvesOnlyFilesInsideTheRoot) {
  const fs::path dir = testing::FreshTempDir("static_server_resolve");
  WriteFileAtomically(dir / "root" / "index.html", "x");
  WriteFileAtomically(dir / "outside.html", "y");
  fs::create_symlink(dir / "outside.html", dir / "root" / "link.html");
  EXPECT_EQ(ResolveRequestPath(dir / "root", "/").filename(), "index.html");
  EXPECT_TRUE(ResolveRequestPath(dir / "root", "/link.html").empty());
  EXPECT_TRUE(ResolveRequestPath(dir / "root", "relative").empty());
  EXPECT_TRUE(ResolveRequestPath(dir / "root", "/%zz").empty());
  EXPECT_EQ(ContentTypeFor("m.glb"), "model/gltf-binary");
}

}  // namespace
}  // namespace ento3d
