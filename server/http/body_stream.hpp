// A response body produced piece by piece, for exports too large to build in memory: the HTTP
// session sends each piece as a chunk of a chunked transfer; `bead export` writes them to a file.
#pragma once

#include <string>

#include "engine/core/result.hpp"

namespace bead::server {

class BodyStream {
 public:
  virtual ~BodyStream() = default;
  // Appends the next piece (some tens of kB) to `out`; true while more follows. An Error ends
  // the body where it is (the HTTP transfer is then cut without its last chunk, so the client
  // sees an incomplete download rather than a short file).
  virtual engine::Result<bool> next(std::string& out) = 0;
};

}  // namespace bead::server
