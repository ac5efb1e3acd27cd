// Prints "DISPLAY MD5" per decoded frame of a .gv stream, in decode order (as gv decode --md5),
// through the installed libgv: an example of <gv/gv.hpp>. Exit status 1 on a damaged stream.
#include <gv/gv.hpp>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: decode_md5 FILE.gv [LOD]\n");
    return 2;
  }
  try {
    gv::Reader r = gv::Reader::open(argv[1], argc == 3 ? std::atoi(argv[2]) : 0);
    for (gv::VideoFrame f; r.next(f);) std::printf("%u %s\n", f.display, f.md5().c_str());
    for (const gv::Damage& d : r.damage()) std::fprintf(stderr, "%s: byte %zu: %s\n", argv[1], d.offset, d.message.c_str());
    std::fprintf(stderr, "libgv %s (bitstream %d): %zu bytes, %zu sequences\n", gv::version(), gv::bitstream_version(),
                 r.bytes(), r.sequences().size());
    return r.damage().empty() ? 0 : 1;
  } catch (const gv::Error& e) {
    std::fprintf(stderr, "decode_md5: %s\n", e.what());
    return 1;
  }
}
