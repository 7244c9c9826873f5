#pragma once
// A keyed hash for the platform's participant ids (docs/study.md "Running on
// Prolific"): the database keeps HMAC-SHA256(key, id), never the id, so it
// holds no platform identity, yet a person who comes back is recognised. The
// key lives in a file beside the database.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace hrc::study {

/// SHA-256 (FIPS 180-4) of `message`.
std::array<std::uint8_t, 32> sha256(std::string_view message);
/// HMAC-SHA256 (RFC 2104) of `message` under `key`, as 64 lowercase hex digits.
std::string hmac_sha256_hex(std::string_view key, std::string_view message);

/// The key in `path` (64 hex digits, 32 bytes, read as bytes), made (from
/// the OS's random source, file mode 0600) when the file does not exist.
/// Throws InputError naming the file when it is not such a key.
std::string load_or_make_key(const std::filesystem::path& path);

}  // namespace hrc::study
