// gv view on cpp-httplib (Debian's libcpp-httplib-dev): the player's site from web_root(), and the
// one stream the user named at /stream/NAME, read from disk in chunks as the page asks for them.
#include "view.hpp"

#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "model/decoder.hpp"

namespace gv {

namespace fs = std::filesystem;

namespace {

std::atomic<httplib::Server*> g_server{nullptr};

extern "C" void stop_on_signal(int) {
  if (httplib::Server* s = g_server.load()) s->stop();
}

bool holds_player(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "index.html", ec) && fs::is_regular_file(dir / "gv_web.wasm", ec);
}

// A URL path segment: unreserved characters as they are, every other byte %XX.
std::string url_encode(const std::string& s) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace

std::string web_root(const std::string& given) {
  std::vector<fs::path> tried;
  if (!given.empty()) {
    if (!holds_player(given)) throw std::runtime_error("--root " + given + ": no web player there (index.html and gv_web.wasm)");
    return given;
  }
  if (const char* env = std::getenv("GV_WEB_ROOT")) {
    if (!holds_player(env)) throw std::runtime_error(std::string("GV_WEB_ROOT=") + env + ": no web player there (index.html and gv_web.wasm)");
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back(exe.parent_path().parent_path() / "share" / "gv" / "web");
#ifdef GV_SITE_DIR
  tried.push_back(GV_SITE_DIR);
#endif
  for (const fs::path& p : tried)
    if (holds_player(p)) return p.string();
  std::string where;
  for (const fs::path& p : tried) where += (where.empty() ? "" : ", ") + p.string();
  throw std::runtime_error("the web player is not built (looked in " + where +
                           "): install emscripten and build with -DGV_WEB=ON (scripts/setup.sh does), or give --root");
}

void serve_view(const ViewOptions& opt, const std::function<void(const std::string& url, const std::string& root)>& ready) {
  const std::string root = web_root(opt.root);
  std::error_code ec;
  const uintmax_t size = fs::file_size(opt.file, ec);
  if (ec) throw std::runtime_error(opt.file + ": " + ec.message());
  {
    // Only a gv stream: its first packet must be a valid sequence header (§3, §4).
    std::ifstream in(opt.file, std::ios::binary);
    std::vector<uint8_t> head(static_cast<size_t>(std::min<uintmax_t>(size, 16u << 20)));
    in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
    if (!in) throw std::runtime_error(opt.file + ": cannot read");
    SequenceHeader h;
    const Status s = peek_sequence_header(head.data(), head.size(), &h);
    if (s != Status::kOk) throw std::runtime_error(opt.file + ": not a gv stream (" + status_text(s) + ")");
  }
  const std::string name = fs::path(opt.file).filename().string();
  const std::string file = opt.file;
  const uint64_t throttle = opt.throttle;

  httplib::Server server;
  // Debian's cpp-httplib compresses text/* with brotli at its slowest setting (9 s for three.js):
  // JavaScript goes out under another of its MIME types, which it leaves alone.
  server.set_file_extension_and_mimetype_mapping("js", "application/x-javascript");
  server.set_file_extension_and_mimetype_mapping("wasm", "application/wasm");
  if (!server.set_mount_point("/", root)) throw std::runtime_error(root + ": cannot serve this folder");
  server.Get("/stream/" + url_encode(name), [file, size, throttle](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content_provider(
        static_cast<size_t>(size), "application/octet-stream",
        [file, throttle](size_t offset, size_t length, httplib::DataSink& sink) {
          std::ifstream in(file, std::ios::binary);
          in.seekg(static_cast<std::streamoff>(offset));
          std::vector<char> buf(std::min<size_t>(length, throttle ? std::max<uint64_t>(throttle / 10, 1) : 1u << 16));
          in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
          const std::streamsize got = in.gcount();
          if (got <= 0) return false;  // the file shrank under us: end the response
          if (throttle)
            std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(1e6 * got / throttle)));
          return sink.write(buf.data(), static_cast<size_t>(got));
        });
  });

  int port = opt.port;
  if (port == 0) {
    port = server.bind_to_any_port(opt.host);
    if (port < 0) throw std::runtime_error("cannot listen on " + opt.host);
  } else if (!server.bind_to_port(opt.host, port)) {
    throw std::runtime_error("cannot listen on " + opt.host + ":" + std::to_string(port) +
                             " (in use? --port 0 takes any free port)");
  }
  std::string url = "http://" + opt.host + ":" + std::to_string(port) + "/?src=stream/" + url_encode(name);
  if (!opt.query.empty()) url += "&" + opt.query;

  g_server = &server;
  struct sigaction sa {};
  sa.sa_handler = stop_on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::thread timer;
  std::atomic<bool> done{false};
  if (opt.seconds > 0)
    timer = std::thread([&] {
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(opt.seconds);
      while (!done && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      server.stop();
    });
  ready(url, root);
  server.listen_after_bind();
  done = true;
  if (timer.joinable()) timer.join();
  g_server = nullptr;
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
}

}  // namespace gv
