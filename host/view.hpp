// gv view: the web player (web/, docs/web.md) and one stream, served on this machine only.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace gv {

struct ViewOptions {
  std::string file;               // the .gv to serve
  std::string root;               // the player's site; empty: found beside gv (web_root())
  std::string host = "127.0.0.1";  // loopback only, unless the user asks for another address
  int port = 8470;                // 0: any free port
  uint64_t throttle = 0;          // bytes/s of the stream (0: as fast as possible), a slow link
  std::string query;              // more of the page's query (lod=2&frame=10, docs/web.md)
  double seconds = 0;             // stop after this long (0: when interrupted)
};

// The folder holding the built player: $GV_WEB_ROOT, or share/gv/web beside an installed gv, or
// the build tree's web/site. Throws, saying how to build it, if none holds the player.
std::string web_root(const std::string& given);

// Serves until interrupted (SIGINT, SIGTERM) or opt.seconds have passed; `ready` gets the page's
// address and the player's folder once the server listens. Throws, naming the file or the address, on a file that is not
// a gv stream or an address it cannot bind.
void serve_view(const ViewOptions& opt, const std::function<void(const std::string& url, const std::string& root)>& ready);

}  // namespace gv
