// Range coder and embedded bit-plane coder: exact round trips, the prefix property of truncated
// payloads, and the error bound a truncated payload guarantees (docs/bitstream.md §7).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "model/entropy.hpp"
#include "model/entropy_enc.hpp"
#include "model/idwt.hpp"

namespace gv {
namespace {

TEST(RangeCoder, RoundTripsSkewedAndRandomBins) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const int count = 1 + static_cast<int>(rng() % 20000);
    const double p1 = (rng() % 1000) / 1000.0;
    std::vector<int> bits(count);
    std::vector<int> ctx(count);
    std::bernoulli_distribution b(p1);
    for (int i = 0; i < count; ++i) { bits[i] = b(rng); ctx[i] = static_cast<int>(rng() % 4); }
    RangeEncoder enc;
    uint16_t pe[4] = {kProbInit, kProbInit, kProbInit, kProbInit};
    for (int i = 0; i < count; ++i) enc.bin(&pe[ctx[i]], bits[i]);
    const std::vector<uint8_t> out = enc.finish();
    RangeDecoder dec(out.data(), out.size());
    uint16_t pd[4] = {kProbInit, kProbInit, kProbInit, kProbInit};
    for (int i = 0; i < count; ++i) {
      ASSERT_TRUE(dec.live()) << "decoder ran out at bin " << i << " of " << count;
      ASSERT_EQ(dec.bin(&pd[ctx[i]]), bits[i]) << "bin " << i;
    }
    EXPECT_EQ(dec.bytes_read(), out.size()) << "decoder and encoder disagree on the length";
  }
}

TEST(RangeCoder, TruncatedStreamDecodesAPrefixOfTheBins) {
  std::mt19937 rng(2);
  std::vector<int> bits(5000);
  for (int& v : bits) v = (rng() % 7) == 0;
  RangeEncoder enc;
  uint16_t pe = kProbInit;
  for (int v : bits) enc.bin(&pe, v);
  const std::vector<uint8_t> out = enc.finish();
  size_t last = 0;
  for (size_t cut = 0; cut <= out.size(); ++cut) {
    RangeDecoder dec(out.data(), cut);
    uint16_t pd = kProbInit;
    size_t i = 0;
    while (i < bits.size() && dec.live()) {
      ASSERT_EQ(dec.bin(&pd), bits[i]) << "cut " << cut << " bin " << i;
      ++i;
    }
    EXPECT_GE(i, last) << "a longer prefix decoded fewer bins";
    last = i;
  }
  EXPECT_EQ(last, bits.size());
}

struct Grid {
  int n, levels;
};

std::vector<Coef> random_coefs(int n, std::mt19937& rng, int max_bits) {
  std::vector<Coef> c(static_cast<size_t>(n) * n);
  std::geometric_distribution<int> g(0.3);
  for (Coef& v : c) {
    const int bits = std::min(max_bits, g(rng));
    const int mag = bits == 0 ? 0 : static_cast<int>(rng() % (1u << bits));
    v = (rng() & 1) ? -mag : mag;
  }
  return c;
}

TEST(BitPlane, LosslessRoundTripEverySize) {
  std::mt19937 rng(3);
  for (const Grid g : {Grid{3, 1}, Grid{5, 2}, Grid{9, 3}, Grid{17, 4}, Grid{13, 2}, Grid{65, 6}, Grid{129, 7}, Grid{25, 3}}) {
    const std::vector<Coef> src = random_coefs(g.n, rng, 18);
    std::vector<uint8_t> shifts(g.levels + 1);
    for (auto& s : shifts) s = static_cast<uint8_t>(rng() % 4);
    ChannelParams p{g.n, g.levels, 16, shifts.data(), 0};
    EncodedChannel e;
    ASSERT_EQ(encode_channel(src.data(), p, &e), Status::kOk);
    p.top_plane = e.top_plane;
    std::vector<Coef> out(src.size());
    std::vector<uint8_t> work(entropy_workspace_bytes(g.n, g.levels));
    ChannelStats st;
    ASSERT_EQ(decode_channel(e.bytes.data(), e.bytes.size(), p, out.data(), work.data(), work.size(), &st), Status::kOk);
    EXPECT_FALSE(st.exhausted);
    EXPECT_EQ(st.planes_complete, e.top_plane);
    EXPECT_EQ(out, src) << "n=" << g.n;
  }
}

TEST(BitPlane, AllZeroChannelCostsNothing) {
  std::vector<Coef> z(17 * 17, 0);
  uint8_t shifts[5] = {0, 0, 0, 0, 0};
  ChannelParams p{17, 4, 16, shifts, 0};
  EncodedChannel e;
  ASSERT_EQ(encode_channel(z.data(), p, &e), Status::kOk);
  EXPECT_EQ(e.top_plane, 0);
  EXPECT_TRUE(e.bytes.empty());
}

// Every cut decodes, and each coefficient's error stays below 2^(top - planes_complete): the bins
// that were decoded are exactly the full stream's (prefix property), so the value is known to
// that plane. The bound is derived from the coding order, not from the decoder's output.
TEST(BitPlane, EveryCutDecodesWithinThePlaneBound) {
  std::mt19937 rng(4);
  const int n = 17, levels = 4;
  const std::vector<Coef> src = random_coefs(n, rng, 12);
  std::vector<uint8_t> shifts(levels + 1, 0);
  ChannelParams p{n, levels, 16, shifts.data(), 0};
  EncodedChannel e;
  ASSERT_EQ(encode_channel(src.data(), p, &e), Status::kOk);
  p.top_plane = e.top_plane;
  std::vector<uint8_t> work(entropy_workspace_bytes(n, levels));
  std::vector<Coef> out(src.size());
  for (size_t cut = 0; cut <= e.bytes.size(); ++cut) {
    ChannelStats st;
    ASSERT_EQ(decode_channel(e.bytes.data(), cut, p, out.data(), work.data(), work.size(), &st), Status::kOk);
    const int64_t bound = int64_t{1} << (e.top_plane - st.planes_complete);
    int64_t err = 0;
    for (size_t i = 0; i < src.size(); ++i) {
      const int64_t d = std::abs(static_cast<int64_t>(src[i]) - out[i]);
      ASSERT_LT(d, bound) << "cut " << cut << " coefficient " << i;
      err += d * d;
    }
    if (cut == e.bytes.size()) { EXPECT_EQ(err, 0); }
    if (st.planes_complete == e.top_plane) { EXPECT_EQ(err, 0); }
  }
}

TEST(BitPlane, DistortionFallsWithRateOnAWaveletImage) {
  // A smooth image's wavelet coefficients: distortion must drop as the cut grows.
  const int n = 65, levels = 6;
  std::vector<Coef> img(static_cast<size_t>(n) * n), tmp(static_cast<size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      img[static_cast<size_t>(r) * n + c] = static_cast<Coef>(20000 * std::sin(r * 0.07) * std::cos(c * 0.05));
  ASSERT_EQ(fdwt(img.data(), n, levels, Filter::kDD137, 16, tmp.data()), Status::kOk);
  std::vector<uint8_t> shifts(levels + 1, 0);
  ChannelParams p{n, levels, 16, shifts.data(), 0};
  EncodedChannel e;
  ASSERT_EQ(encode_channel(img.data(), p, &e), Status::kOk);
  p.top_plane = e.top_plane;
  std::vector<uint8_t> work(entropy_workspace_bytes(n, levels));
  std::vector<Coef> out(img.size());
  double prev = 1e300;
  for (size_t cut : {size_t{8}, size_t{32}, size_t{128}, size_t{512}, e.bytes.size()}) {
    if (cut > e.bytes.size()) continue;
    ChannelStats st;
    decode_channel(e.bytes.data(), cut, p, out.data(), work.data(), work.size(), &st);
    double se = 0;
    for (size_t i = 0; i < img.size(); ++i) se += static_cast<double>(img[i] - out[i]) * (img[i] - out[i]);
    EXPECT_LT(se, prev) << "cut " << cut;
    prev = se;
  }
  EXPECT_EQ(prev, 0.0);
}

// An encoder that cuts at `limit` bytes stops past it: what it returns is the lossless payload's
// first bytes, more than `limit` of them, and its pass ends are the lossless run's. A pass end is
// exactly the bytes that decode to it: at a plane's last pass the decoder completes that plane,
// one byte less and it does not (the decoder's own count, not the encoder's).
TEST(BitPlane, ALimitedEncodeIsAPrefixAndPassEndsAreExact) {
  std::mt19937 rng(5);
  const int n = 65, levels = 6, subbands = subband_count(levels);
  const std::vector<Coef> src = random_coefs(n, rng, 14);
  std::vector<uint8_t> shifts(levels + 1, 0);
  ChannelParams p{n, levels, 16, shifts.data(), 0};
  EncodedChannel full;
  ASSERT_EQ(encode_channel(src.data(), p, &full), Status::kOk);
  ASSERT_TRUE(full.complete);
  ASSERT_EQ(full.pass_bytes.size(), static_cast<size_t>(full.top_plane * subbands));
  EXPECT_EQ(full.pass_bytes.back(), full.bytes.size());
  for (size_t limit : {size_t{0}, size_t{1}, size_t{40}, size_t{700}, full.bytes.size() - 6, full.bytes.size()}) {
    EncodedChannel e;
    ASSERT_EQ(encode_channel(src.data(), p, &e, limit), Status::kOk);
    EXPECT_EQ(e.top_plane, full.top_plane);
    if (e.complete) {
      EXPECT_EQ(e.bytes, full.bytes) << "limit " << limit;
      EXPECT_EQ(e.pass_bytes, full.pass_bytes) << "limit " << limit;
      continue;
    }
    EXPECT_GT(e.bytes.size(), limit);
    ASSERT_LE(e.bytes.size(), full.bytes.size());
    EXPECT_TRUE(std::equal(e.bytes.begin(), e.bytes.end(), full.bytes.begin())) << "limit " << limit;
    ASSERT_LE(e.pass_bytes.size(), full.pass_bytes.size());
    EXPECT_TRUE(std::equal(e.pass_bytes.begin(), e.pass_bytes.end(), full.pass_bytes.begin())) << "limit " << limit;
  }
  p.top_plane = full.top_plane;
  std::vector<uint8_t> work(entropy_workspace_bytes(n, levels));
  std::vector<Coef> out(src.size());
  for (int plane = 1; plane <= full.top_plane; ++plane) {
    const size_t end = full.pass_bytes[static_cast<size_t>(plane) * subbands - 1];
    ChannelStats at, before;
    decode_channel(full.bytes.data(), end, p, out.data(), work.data(), work.size(), &at);
    decode_channel(full.bytes.data(), end - 1, p, out.data(), work.data(), work.size(), &before);
    EXPECT_EQ(at.planes_complete, plane) << "plane " << plane << " ends at byte " << end;
    EXPECT_EQ(before.planes_complete, plane - 1) << "plane " << plane << " ends at byte " << end;
  }
}

TEST(BitPlane, RejectsTopPlaneAndSmallWorkspace) {
  std::vector<Coef> out(9 * 9);
  std::vector<uint8_t> work(entropy_workspace_bytes(9, 3));
  uint8_t shifts[4] = {};
  ChannelParams p{9, 3, 16, shifts, 31};
  EXPECT_EQ(decode_channel(nullptr, 0, p, out.data(), work.data(), work.size(), nullptr), Status::kBadTopPlane);
  p.top_plane = 5;
  EXPECT_EQ(decode_channel(nullptr, 0, p, out.data(), work.data(), work.size() - 1, nullptr), Status::kWorkspaceTooSmall);
}

}  // namespace
}  // namespace gv
