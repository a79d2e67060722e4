#include "ftsim/coproc/crc32c.h"

#include <array>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace ftsim::coproc {
namespace {

constexpr std::uint32_t kPoly = 0x82F63B78u;  // reflected Castagnoli polynomial

// Slicing-by-8 tables: table[k][b] is the CRC of byte b followed by k zeros.
constexpr std::array<std::array<std::uint32_t, 256>, 8> makeTables() {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
  for (std::uint32_t b = 0; b < 256; ++b) {
    std::uint32_t c = b;
    for (int i = 0; i < 8; ++i) c = (c >> 1) ^ ((c & 1) ? kPoly : 0);
    t[0][b] = c;
  }
  for (int k = 1; k < 8; ++k)
    for (int b = 0; b < 256; ++b) t[k][b] = (t[k - 1][b] >> 8) ^ t[0][t[k - 1][b] & 0xff];
  return t;
}
constexpr auto kTables = makeTables();

#if defined(__x86_64__)
// The crc32 instruction has a latency of three cycles and a throughput of
// one, so one dependency chain runs at a third of the possible speed. Long
// buffers are therefore cut into three equal blocks whose CRCs run
// interleaved (three independent chains) and are combined afterwards:
// CRC(A‖B) = shift(CRC(A), |B|) ⊕ CRC₀(B), where shift appends |B| zero bytes
// (a linear map, applied here through four 256-entry tables) and CRC₀ starts
// from a zero register. The blocks are kLong bytes, then kShort bytes for the
// tail, as in Mark Adler's crc32c.c; the result is bit-identical to the
// single-chain loop.
constexpr std::size_t kLong = 8192;
constexpr std::size_t kShort = 256;

// Multiplies the 32×32 GF(2) matrix `m` (column i = image of bit i) by `v`.
constexpr std::uint32_t gf2Times(const std::array<std::uint32_t, 32>& m, std::uint32_t v) {
  std::uint32_t r = 0;
  for (int i = 0; v; ++i, v >>= 1)
    if (v & 1) r ^= m[i];
  return r;
}

// The operator that appends `len` zero bytes to a raw (uninverted) CRC
// register, as four byte-indexed tables.
using ShiftTables = std::array<std::array<std::uint32_t, 256>, 4>;
constexpr ShiftTables makeShift(std::size_t len) {
  // One zero bit: the register shifts right, folding in the polynomial.
  std::array<std::uint32_t, 32> op{};
  op[0] = kPoly;
  for (int i = 1; i < 32; ++i) op[i] = 1u << (i - 1);
  // Square up to one zero byte (8 bits), then to len bytes by binary powers.
  auto square = [](const std::array<std::uint32_t, 32>& m) {
    std::array<std::uint32_t, 32> r{};
    for (int i = 0; i < 32; ++i) r[i] = gf2Times(m, m[i]);
    return r;
  };
  for (int i = 0; i < 3; ++i) op = square(op);  // 2, 4, 8 bits
  std::array<std::uint32_t, 32> acc{};
  for (int i = 0; i < 32; ++i) acc[i] = 1u << i;  // identity
  for (std::size_t n = len; n; n >>= 1) {
    if (n & 1) {
      std::array<std::uint32_t, 32> r{};
      for (int i = 0; i < 32; ++i) r[i] = gf2Times(op, acc[i]);
      acc = r;
    }
    op = square(op);
  }
  ShiftTables t{};
  for (int k = 0; k < 4; ++k)
    for (std::uint32_t b = 0; b < 256; ++b) t[k][b] = gf2Times(acc, b << (8 * k));
  return t;
}
constexpr ShiftTables kShiftLong = makeShift(kLong);
constexpr ShiftTables kShiftShort = makeShift(kShort);

inline std::uint32_t shift(const ShiftTables& t, std::uint32_t c) {
  return t[0][c & 0xff] ^ t[1][(c >> 8) & 0xff] ^ t[2][(c >> 16) & 0xff] ^ t[3][c >> 24];
}

inline std::uint64_t word(const std::uint8_t* q) {
  std::uint64_t w;
  std::memcpy(&w, q, 8);
  return w;
}

// Three interleaved chains over blocks of `block` bytes while they last;
// advances `p` and `n`.
__attribute__((target("sse4.2"))) void crcTriple(std::uint64_t& c0, const std::uint8_t*& p,
                                                 std::size_t& n, std::size_t block,
                                                 const ShiftTables& t) {
  while (n >= 3 * block) {
    std::uint64_t c1 = 0, c2 = 0;
    for (const std::uint8_t* end = p + block; p < end; p += 8) {
      c0 = _mm_crc32_u64(c0, word(p));
      c1 = _mm_crc32_u64(c1, word(p + block));
      c2 = _mm_crc32_u64(c2, word(p + 2 * block));
    }
    c0 = shift(t, static_cast<std::uint32_t>(c0)) ^ static_cast<std::uint32_t>(c1);
    c0 = shift(t, static_cast<std::uint32_t>(c0)) ^ static_cast<std::uint32_t>(c2);
    p += 2 * block;
    n -= 3 * block;
  }
}

__attribute__((target("sse4.2"))) std::uint32_t crc32cHardware(std::span<const std::uint8_t> data,
                                                               std::uint32_t crc) {
  std::uint64_t c0 = ~crc;
  const std::uint8_t* p = data.data();
  std::size_t n = data.size();
  crcTriple(c0, p, n, kLong, kShiftLong);
  crcTriple(c0, p, n, kShort, kShiftShort);
  for (; n >= 8; n -= 8, p += 8) c0 = _mm_crc32_u64(c0, word(p));
  auto c32 = static_cast<std::uint32_t>(c0);
  for (; n > 0; --n, ++p) c32 = _mm_crc32_u8(c32, *p);
  return ~c32;
}

bool hasSse42() {
  static const bool has = __builtin_cpu_supports("sse4.2");
  return has;
}
#endif

}  // namespace

std::uint32_t crc32cScalar(std::span<const std::uint8_t> data, std::uint32_t crc) {
  std::uint32_t c = ~crc;
  const std::uint8_t* p = data.data();
  std::size_t n = data.size();
  for (; n >= 8; n -= 8, p += 8) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;
    c = kTables[7][lo & 0xff] ^ kTables[6][(lo >> 8) & 0xff] ^ kTables[5][(lo >> 16) & 0xff] ^
        kTables[4][lo >> 24] ^ kTables[3][hi & 0xff] ^ kTables[2][(hi >> 8) & 0xff] ^
        kTables[1][(hi >> 16) & 0xff] ^ kTables[0][hi >> 24];
  }
  for (; n > 0; --n, ++p) c = (c >> 8) ^ kTables[0][(c ^ *p) & 0xff];
  return ~c;
}

std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t crc) {
#if defined(__x86_64__)
  if (hasSse42()) return crc32cHardware(data, crc);
#endif
  return crc32cScalar(data, crc);
}

}  // namespace ftsim::coproc
