#pragma once

#include <string>

namespace bead::engine {

// The shortest text that reads back as the same double ("2", "0.1", "1e-07"), for messages.
std::string number_text(double value);

}  // namespace bead::engine
