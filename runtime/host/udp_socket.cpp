#include "udp_socket.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace aamrt::host {

int bindUdpSocket(const char* bindAddress, int port, const char* what, int* boundPort, char* error,
                  std::size_t errorSize)
{
    if (port < 0 || port > 65535) {
        std::snprintf(error, errorSize, "port %d for %s is out of range 0..65535", port, what);
        return -EINVAL;
    }
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(std::uint16_t(port));
    if (::inet_pton(AF_INET, bindAddress, &address.sin_addr) != 1) {
        std::snprintf(error, errorSize, "'%s' for %s is not an IPv4 address", bindAddress, what);
        return -EINVAL;
    }
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        const int err = errno;
        std::snprintf(error, errorSize, "cannot create a socket for %s: %s", what, std::strerror(err));
        return -err;
    }
    if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        const int err = errno;
        std::snprintf(error, errorSize, "cannot listen for %s on %s:%d: %s", what, bindAddress, port,
                      std::strerror(err));
        ::close(fd);
        return -err;
    }
    // The port asked for, or the one the kernel chose for port 0.
    socklen_t length = sizeof address;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
    if (boundPort)
        *boundPort = ntohs(address.sin_port);
    return fd;
}

}  // namespace aamrt::host
