#pragma once
/// SHA-256 of a file's bytes (OpenSSL libcrypto), as 64 lower-case hex digits.
#include <filesystem>
#include <string>

namespace shadecheck::compare {

/// Throws Error{io} when the file cannot be read.
std::string sha256_file(const std::filesystem::path& file);
/// SHA-256 of a byte string (tests: the FIPS 180-2 vectors).
std::string sha256_bytes(const std::string& bytes);

}  // namespace shadecheck::compare
