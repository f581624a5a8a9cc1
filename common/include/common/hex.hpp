// Bytes as lower-case hexadecimal text, two digits a byte: digests, salts and tokens.
//
//   common::to_hex("\x0f\xa0")  // "0fa0"
#pragma once

#include <string>
#include <string_view>

namespace common {

std::string to_hex(std::string_view bytes);

}  // namespace common
