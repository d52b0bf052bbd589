#pragma once

#include <string>

#include "db/store.hpp"
#include "engine/core/result.hpp"
#include "server/http/authenticator.hpp"

namespace bead::server {

// Admins see every patient; a therapist only their own. Any other patient (and one from before
// accounts, which has no owner) gets the same not_found, naming `field`, as an id that does not
// exist, so ids reveal nothing.
engine::Status patient_visible(const db::PatientRecord& patient, const Principal& actor,
                               const std::string& field);

}  // namespace bead::server
