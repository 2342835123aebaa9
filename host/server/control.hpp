// The host's local control socket, client side: one ControlRequest, one ControlReply. The
// server answers list requests itself and relays a booth request to that booth over its
// link, answering with the booth's reply.
#pragma once

#include <chrono>
#include <filesystem>

#include "common/wire/frame.hpp"

namespace bodybooth::server {

// Throws std::runtime_error naming the socket when the server cannot be reached or does not
// answer within `timeout`.
wire::v1::ControlReply control(const std::filesystem::path& socket,
                               const wire::v1::ControlRequest& request,
                               std::chrono::seconds timeout);

}  // namespace bodybooth::server
