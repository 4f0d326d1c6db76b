#pragma once
// Private: the physical layout of an E57 1.0 file (ASTM E2807) shared by its reader and its
// writer. The file is a sequence of 1024-byte pages; each page carries 1020 bytes of the
// "logical" file and a CRC-32C (Castagnoli) of them, stored big-endian. Offsets in the header,
// the XML and the binary sections are physical; lengths are logical.

#include <cstddef>
#include <cstdint>

namespace pcl_spinrec::io_detail::e57 {

constexpr std::size_t kPageSize = 1024;         ///< physical bytes per page
constexpr std::size_t kPagePayload = 1020;      ///< logical bytes per page (the rest is the CRC)
constexpr std::size_t kHeaderSize = 48;         ///< file header at offset 0
constexpr std::size_t kSectionHeaderSize = 32;  ///< compressed-vector section header
constexpr std::size_t kMaxPacket = 65536;  ///< a packet's length is stored minus one in 16 bits

/// The bit-pack decoder's accumulator: a value of up to 64 bits plus the up to 7 bits before it.
__extension__ typedef unsigned __int128 Bits;

/// Physical offset -> logical offset (the byte within a page's CRC maps to the next page).
inline std::uint64_t logicalOffset(std::uint64_t physical) {
  const std::uint64_t in_page = physical % kPageSize;
  return physical / kPageSize * kPagePayload + (in_page < kPagePayload ? in_page : kPagePayload);
}

/// Logical offset -> physical offset.
inline std::uint64_t physicalOffset(std::uint64_t logical) {
  return logical / kPagePayload * kPageSize + logical % kPagePayload;
}

/// CRC-32C (polynomial 0x1EDC6F41, reflected, initial and final value 0xFFFFFFFF).
std::uint32_t crc32c(const char* data, std::size_t n);

inline std::uint32_t readBigEndian32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t{u[0]} << 24 | std::uint32_t{u[1]} << 16 | std::uint32_t{u[2]} << 8 | u[3];
}

}  // namespace pcl_spinrec::io_detail::e57
