#pragma once
// Internal: the backend factories, compiled only when their vendor is enabled.
#include <memory>

#include "hvt/transport/transport.hpp"

namespace hvt::transport::internal {

/// Highest participant index probed by unicast discovery on one host (both vendors).
inline constexpr int kMaxParticipantsPerHost = 24;

std::unique_ptr<Participant> CreateFastDdsParticipant(const TransportConfig& c);
std::unique_ptr<Participant> CreateCycloneDdsParticipant(const TransportConfig& c);
std::unique_ptr<Participant> CreateInProcessParticipant(const TransportConfig& c);

}  // namespace hvt::transport::internal
