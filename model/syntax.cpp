// gv reference model: packet, header and side-information parsers (docs/bitstream.md §3-§4, §6).
#include "syntax.hpp"

#include "bits.hpp"
#include "idwt.hpp"

namespace gv {

const char* status_text(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kTruncated: return "input ends inside a syntax element";
    case Status::kBadSync: return "packet sync word missing";
    case Status::kBadCrc: return "packet crc32 mismatch";
    case Status::kBadPacketType: return "unknown packet_type";
    case Status::kBadVersion: return "unsupported version";
    case Status::kBadGrid: return "grid_size/levels out of range (N must be c*2^L+1)";
    case Status::kBadFilter: return "unknown filter";
    case Status::kBadBitDepth: return "bit_depth out of range 8..16";
    case Status::kBadShift: return "subband shift out of range 0..6";
    case Status::kBadDequant: return "dequantization exponent out of range 0..62";
    case Status::kBadPatchGrid: return "patch_grid out of range 1..min(16,N)";
    case Status::kBadOverlap: return "overlap out of range 0..256";
    case Status::kBadWeightTable: return "weight_table entry not in 1..256 or increasing";
    case Status::kBadStitch: return "stitch sideband position out of range or used twice";
    case Status::kBadFrameType: return "frame_type or mode field out of range";
    case Status::kBadReference: return "reference frame not in the reference buffer";
    case Status::kBadTransform: return "coefficient precision field out of range";
    case Status::kBadCoefficient: return "affine/blend coefficient out of range";
    case Status::kBadTopPlane: return "top_plane out of range 0..30";
    case Status::kBadPayloadLength: return "length field exceeds the packet";
    case Status::kBadIndex: return "index packet malformed";
    case Status::kNoSequenceHeader: return "frame before any sequence header";
    case Status::kWorkspaceTooSmall: return "workspace too small";
    case Status::kHardwareFault: return "decoder core fault";
    case Status::kLimitExceeded: return "exceeds the decoder's limits";
    case Status::kBadMesh: return "connectivity or vertex places invalid";
    case Status::kBadVertices: return "field out of range, payload exhausted or reference layer missing";
    case Status::kRangeOverflow: return "value outside the idwt datapath range";
  }
  return "unknown status";
}

Status parse_packet(const uint8_t* data, size_t len, Packet* out) {
  if (len < kPacketHeaderBytes) return Status::kTruncated;
  for (int i = 0; i < 4; ++i)
    if (data[i] != kSync[i]) return Status::kBadSync;
  ByteReader r(data + 4, len - 4);
  const uint8_t type = r.u8();
  const uint8_t reserved = r.u8();
  const uint32_t plen = r.u32();
  if (plen > kMaxPacketPayload) return Status::kBadPayloadLength;
  if (len - kPacketOverhead < plen || len < kPacketOverhead) return Status::kTruncated;
  const uint32_t want = crc32(data + 4, kPacketHeaderBytes - 4 + plen);
  ByteReader c(data + kPacketHeaderBytes + plen, 4);
  if (c.u32() != want) return Status::kBadCrc;
  if (reserved != 0 || type < 1 || type > 5) return Status::kBadPacketType;
  out->type = static_cast<PacketType>(type);
  out->payload = data + kPacketHeaderBytes;
  out->payload_len = plen;
  out->total_len = kPacketOverhead + plen;
  return Status::kOk;
}

void perimeter_rc(int n, int q, int* row, int* col) {
  const int e = n - 1;
  if (q < e) { *row = 0; *col = q; }
  else if (q < 2 * e) { *row = q - e; *col = e; }
  else if (q < 3 * e) { *row = e; *col = e - (q - 2 * e); }
  else { *row = e - (q - 3 * e); *col = 0; }
}

namespace {

// Marks perimeter position q as used; false if out of range or already used.
bool claim(uint8_t* used, int per, uint32_t q) {
  if (q >= static_cast<uint32_t>(per)) return false;
  const uint8_t bit = static_cast<uint8_t>(1u << (q & 7));
  if (used[q >> 3] & bit) return false;
  used[q >> 3] |= bit;
  return true;
}

}  // namespace

Status parse_sequence_header(const uint8_t* payload, size_t len, SequenceHeader* h) {
  ByteReader r(payload, len);
  *h = SequenceHeader{};
  h->version = r.u8();
  const uint8_t reserved = r.u8();
  h->n = r.u16();
  h->levels = r.u8();
  const uint8_t filter = r.u8();
  h->bit_depth = r.u8();
  h->patch_grid = r.u8();
  if (!r.ok()) return Status::kTruncated;
  if (h->version != kVersion || reserved != 0) return Status::kBadVersion;
  if (!grid_ok(h->n, h->levels)) return Status::kBadGrid;
  if (filter >= kFilterCount) return Status::kBadFilter;
  h->filter = static_cast<Filter>(filter);
  if (h->bit_depth < kMinBitDepth || h->bit_depth > kMaxBitDepth) return Status::kBadBitDepth;
  if (h->patch_grid < 1 || h->patch_grid > kMaxPatchGrid || h->patch_grid > h->n)
    return Status::kBadPatchGrid;
  for (int i = 0; i <= h->levels; ++i) {
    h->shifts[i] = r.u8();
    if (h->shifts[i] > kMaxShift) return Status::kBadShift;
  }
  for (int c = 0; c < kChannels; ++c) h->origin[c] = r.s32();
  for (int c = 0; c < kChannels; ++c) h->step[c] = r.u32();
  h->exponent = r.u8();
  h->fps_num = r.u16();
  h->fps_den = r.u16();
  h->frame_count = r.u32();
  h->overlap = r.u16();
  if (!r.ok()) return Status::kTruncated;
  if (h->exponent > 62) return Status::kBadDequant;
  if (h->overlap > kMaxOverlap) return Status::kBadOverlap;
  for (int d = 0; d < h->overlap; ++d) {
    h->weight_table[d] = r.u16();
    if (!r.ok()) return Status::kTruncated;
    const uint16_t prev = d == 0 ? kWeightOne : h->weight_table[d - 1];
    if (h->weight_table[d] < 1 || h->weight_table[d] > prev) return Status::kBadWeightTable;
  }
  const int per = perimeter(h->n);
  uint8_t used[(4 * (kMaxGrid - 1) + 7) / 8] = {};
  h->group_count = r.u16();
  h->stitch_groups = r.here();
  for (int g = 0; g < h->group_count; ++g) {
    const uint8_t count = r.u8();
    if (!r.ok()) return Status::kTruncated;
    if (count < 2 || count > kMaxGroupSize) return Status::kBadStitch;
    for (int k = 0; k < count; ++k) {
      const uint16_t q = r.u16();
      if (!r.ok()) return Status::kTruncated;
      if (!claim(used, per, q)) return Status::kBadStitch;
    }
  }
  h->run_count = r.u16();
  h->stitch_runs = r.here();
  for (int i = 0; i < h->run_count; ++i) {
    const uint16_t a = r.u16(), b = r.u16(), length = r.u16();
    const uint8_t dir = r.u8();
    if (!r.ok()) return Status::kTruncated;
    if (length < 1 || dir > 1 || a >= per || b >= per || 2 * length > per)
      return Status::kBadStitch;
    for (int k = 0; k < length; ++k) {
      const uint32_t qa = (a + k) % per;
      const uint32_t qb = dir ? (b + k) % per : (b + per - k % per) % per;
      if (!claim(used, per, qa) || !claim(used, per, qb)) return Status::kBadStitch;
    }
  }
  if (!r.ok()) return Status::kTruncated;
  if (r.remaining() != 0) return Status::kBadPayloadLength;
  return Status::kOk;
}

uint16_t stitch_group_size(const SequenceHeader& h, int g, const uint8_t** positions) {
  const uint8_t* p = h.stitch_groups;
  for (int i = 0; i < g; ++i) p += 1 + 2 * p[0];
  *positions = p + 1;
  return p[0];
}

StitchRun stitch_run(const SequenceHeader& h, int i) {
  ByteReader r(h.stitch_runs + 7 * static_cast<size_t>(i), 7);
  StitchRun s;
  s.a = r.u16();
  s.b = r.u16();
  s.length = r.u16();
  s.dir = r.u8();
  return s;
}

Status parse_frame_header(const uint8_t* payload, size_t len, FrameHeader* f) {
  ByteReader r(payload, len);
  *f = FrameHeader{};
  const uint8_t type = r.u8(), t0 = r.u8(), t1 = r.u8(), bm = r.u8();
  f->display = r.u32();
  f->ref[0] = r.u32();
  f->ref[1] = r.u32();
  f->affine_frac = r.u8();
  f->translation_frac = r.u8();
  f->blend_frac = r.u8();
  f->gamma_frac = r.u8();
  f->side_len = r.u32();
  if (!r.ok()) return Status::kTruncated;
  if (type > 2 || t0 > 2 || t1 > 2 || bm > 1) return Status::kBadFrameType;
  f->type = static_cast<FrameType>(type);
  f->tmode[0] = static_cast<TransformMode>(t0);
  f->tmode[1] = static_cast<TransformMode>(t1);
  f->bmode = static_cast<BlendMode>(bm);
  if (f->type == FrameType::kI && (t0 || t1 || bm)) return Status::kBadFrameType;
  if (f->type == FrameType::kP && (t1 || bm)) return Status::kBadFrameType;
  if (f->affine_frac < kMinAffineFrac || f->affine_frac > kMaxAffineFrac || f->translation_frac > f->affine_frac ||
      f->blend_frac < kMinBlendFrac || f->blend_frac > kMaxBlendFrac || f->gamma_frac > f->blend_frac)
    return Status::kBadTransform;
  if (f->side_len > r.remaining()) return r.ok() ? Status::kBadPayloadLength : Status::kTruncated;
  f->side = r.bytes(f->side_len);
  for (int c = 0; c < kChannels; ++c) {
    f->top_plane[c] = r.u8();
    f->payload_len[c] = r.u32();
    if (!r.ok()) return Status::kTruncated;
    if (f->top_plane[c] > kMaxTopPlane) return Status::kBadTopPlane;
    if (f->payload_len[c] > r.remaining()) return Status::kBadPayloadLength;
    f->payload[c] = r.bytes(f->payload_len[c]);
  }
  if (r.remaining() != 0) return Status::kBadPayloadLength;
  return Status::kOk;
}

namespace {

// One coefficient: predictor + se(v) delta, range-checked against |value| < 2^limit_bits.
bool read_coef(BitReader& br, int64_t pred, int limit_bits, int32_t* out) {
  const int32_t delta = br.se();
  if (!br.ok()) return false;
  const int64_t v = pred + delta;
  const int64_t lim = int64_t{1} << limit_bits;
  if (v <= -lim || v >= lim) return false;
  *out = static_cast<int32_t>(v);
  return true;
}

}  // namespace

Status parse_side(const SequenceHeader& h, const FrameHeader& f, int32_t* affine0,
                  int32_t* affine1, int32_t* blend) {
  BitReader br(f.side, f.side_len);
  const int refs = f.type == FrameType::kB ? 2 : (f.type == FrameType::kP ? 1 : 0);
  int32_t* dst[2] = {affine0, affine1};
  for (int r = 0; r < refs; ++r) {
    const int count = transform_count(h, f.tmode[r]);
    for (int p = 0; p < count; ++p) {
      for (int k = 0; k < kAffineCoefs; ++k) {
        const bool translation = (k % 4) == 3;
        int64_t pred;
        const int q = neighbour_patch(p, count == 1 ? 1 : h.patch_grid);
        if (q >= 0) pred = dst[r][q * kAffineCoefs + k];
        else pred = (!translation && k / 4 == k % 4) ? (int64_t{1} << f.affine_frac) : 0;
        const int lim = translation ? h.bit_depth + 1 + f.translation_frac : f.affine_frac + 4;
        if (!read_coef(br, pred, lim, &dst[r][p * kAffineCoefs + k]))
          return br.ok() ? Status::kBadCoefficient : Status::kTruncated;
      }
    }
  }
  if (f.type == FrameType::kB) {
    const int count = blend_count(h, f.bmode);
    for (int p = 0; p < count; ++p) {
      for (int k = 0; k < kBlendCoefs; ++k) {
        const bool gamma = (k % 3) == 2;
        int64_t pred;
        const int q = neighbour_patch(p, count == 1 ? 1 : h.patch_grid);
        if (q >= 0) pred = blend[q * kBlendCoefs + k];
        else pred = gamma ? 0 : (int64_t{1} << (f.blend_frac - 1));
        const int lim = gamma ? h.bit_depth + 1 + f.gamma_frac : f.blend_frac + 2;
        if (!read_coef(br, pred, lim, &blend[p * kBlendCoefs + k]))
          return br.ok() ? Status::kBadCoefficient : Status::kTruncated;
      }
    }
  }
  return Status::kOk;
}

Status parse_index_count(const uint8_t* payload, size_t len, uint32_t* count) {
  ByteReader r(payload, len);
  *count = r.u32();
  if (!r.ok()) return Status::kBadIndex;
  if (len - 4 != static_cast<size_t>(*count) * 13) return Status::kBadIndex;
  return Status::kOk;
}

Status parse_index_entry(const uint8_t* payload, size_t len, uint32_t i, IndexEntry* out) {
  const size_t at = 4 + static_cast<size_t>(i) * 13;
  if (at + 13 > len) return Status::kBadIndex;
  ByteReader r(payload + at, 13);
  out->display = r.u32();
  const uint8_t t = r.u8();
  out->offset = r.u64();
  if (t > 2) return Status::kBadIndex;
  out->type = static_cast<FrameType>(t);
  return Status::kOk;
}

}  // namespace gv
