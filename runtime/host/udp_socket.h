// A UDP socket bound for receiving, shared by the player's OSC input and the avatar stream's
// source, so both report a bad address, a port out of range and a port in use the same way.
#pragma once

#include <cstddef>

namespace aamrt::host {

// Binds a non-blocking, close-on-exec IPv4 UDP socket to bindAddress:port ("127.0.0.1", or
// "0.0.0.0" for every interface; port 0 takes a free one). Returns the descriptor and sets
// *boundPort to the port bound; or returns a negative errno after writing the problem into
// `error`, each message starting with `what` ("OSC", "the avatar stream"):
//   "port 70000 for OSC is out of range 0..65535", "'localhost' for OSC is not an IPv4 address",
//   "cannot listen for OSC on 127.0.0.1:9000: Address already in use".
int bindUdpSocket(const char* bindAddress, int port, const char* what, int* boundPort, char* error,
                  std::size_t errorSize);

}  // namespace aamrt::host
