// A minimal static HTTP/1.0 file server for `ento3d view`: GET and HEAD of
// files under one folder, bound to 127.0.0.1 unless told otherwise, one
// request per connection. It serves the report to a browser on the same
// machine; it is not a general web server (no ranges, no keep-alive).
#pragma once

#include <atomic>
#include <filesystem>
#include <string>

namespace ento3d {

struct StaticServerOptions {
  // Interface to listen on; 127.0.0.1 keeps the report on this machine.
  std::string address = "127.0.0.1";
  // TCP port; 0 picks a free one.
  int port = 8000;

  bool Check(std::string* error) const;
};

class StaticServer {
 public:
  // Binds and listens; throws Error naming the address and port (e.g. in
  // use, with the fix) when it cannot.
  StaticServer(const std::filesystem::path& root,
               const StaticServerOptions& options);
  ~StaticServer();
  StaticServer(const StaticServer&) = delete;
  StaticServer& operator=(const StaticServer&) = delete;

  int port() const { return port_; }
  std::string Url() const;

  // Serves requests until `stop` becomes true (checked every 0.2 s).
  void Serve(const std::atomic<bool>& stop);
  // Serves one connection if one arrives within `timeout_ms`; returns
  // whether one was served.
  bool ServeOne(int timeout_ms);

 private:
  std::filesystem::path root_;
  std::string address_;
  int fd_ = -1;
  int port_ = 0;
};

// The file a request path maps to under `root`, or "" when it escapes the
// root or names no file ("/" and folders map to their index.html).
std::filesystem::path ResolveRequestPath(const std::filesystem::path& root,
                                         const std::string& request_path);

// The Content-Type for a file name.
std::string ContentTypeFor(const std::filesystem::path& path);

}  // namespace ento3d
