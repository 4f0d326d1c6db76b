// The E57 reader on arbitrary bytes. Byte 0: bit 0 reseals every page's CRC-32C after the
// mutation (so the fuzzer gets past the checksums into the XML and the binary sections; clear,
// the checksums themselves are tested), bit 1 loads a mesh instead of a cloud, bits 2-3 the
// scan (-1, 0, 1, 2); the rest is the file.
#include <cstdint>
#include <string>

#include "e57_format.h"
#include "fuzz_pcl_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  namespace e57 = pcl_spinrec::io_detail::e57;
  const std::uint8_t selector = data[0];
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  if (selector & 1)
    for (std::size_t page = 0; page + e57::kPageSize <= bytes.size(); page += e57::kPageSize) {
      const std::uint32_t crc = e57::crc32c(&bytes[page], e57::kPagePayload);
      for (int b = 0; b < 4; ++b)
        bytes[page + e57::kPagePayload + b] = static_cast<char>((crc >> (24 - 8 * b)) & 0xFF);
    }
  const std::string path = pcl_spinrec::fuzz::writeScratch(
      reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), "e57");
  const int scan = static_cast<int>((selector >> 2) & 3) - 1;
  pcl_spinrec::fuzz::loadScanChecked(path, (selector & 2) != 0, scan, std::nullopt);
  return 0;
}
