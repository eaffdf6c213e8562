#include "targetkit/core/error.hpp"

#include <fmt/format.h>

namespace targetkit {

std::string message_number(double v) { return fmt::format("{:.15g}", v); }

}  // namespace targetkit
