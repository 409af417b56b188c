#pragma once
// Base64 (RFC 4648, with padding): how the report embeds binary arrays (map points) in the page,
// a third of the size of the same numbers as JSON text and decoded by the browser's atob().
#include <cstddef>
#include <string>

namespace arbor::report {

std::string base64_encode(const void* data, std::size_t bytes);

}  // namespace arbor::report
