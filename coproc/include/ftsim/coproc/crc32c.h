// CRC-32C (Castagnoli), the checksum of every frame payload.
//
// crc32c() uses the SSE4.2 crc32 instruction when the CPU has it (checked
// once at run time) and a table-driven scalar reference otherwise; both give
// identical results (tested). Thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace ftsim::coproc {

/// CRC-32C of `data`, continuing from `crc` (0 to start).
std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t crc = 0);

/// The table-driven reference implementation.
std::uint32_t crc32cScalar(std::span<const std::uint8_t> data, std::uint32_t crc = 0);

}  // namespace ftsim::coproc
