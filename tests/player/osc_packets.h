// Hand-made OSC packets for tests (independent of the parser under test), and a UDP sender.
#pragma once

#include <arpa/inet.h>
#include <cstdint>
#include <cstring>
#include <netinet/in.h>
#include <string>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

namespace aam::player::test {

class OscBuilder {
public:
    OscBuilder& string(const std::string& s)
    {
        bytes_.insert(bytes_.end(), s.begin(), s.end());
        do
            bytes_.push_back(0);
        while (bytes_.size() % 4);
        return *this;
    }
    OscBuilder& int32(int32_t v) { return word(uint32_t(v)); }
    OscBuilder& float32(float f)
    {
        uint32_t bits;
        std::memcpy(&bits, &f, 4);
        return word(bits);
    }
    OscBuilder& float64(double d)
    {
        uint64_t bits;
        std::memcpy(&bits, &d, 8);
        word(uint32_t(bits >> 32));
        return word(uint32_t(bits));
    }
    OscBuilder& word(uint32_t v)
    {
        for (int shift = 24; shift >= 0; shift -= 8)
            bytes_.push_back(uint8_t(v >> shift));
        return *this;
    }
    OscBuilder& raw(const std::vector<uint8_t>& more)
    {
        bytes_.insert(bytes_.end(), more.begin(), more.end());
        return *this;
    }
    const std::vector<uint8_t>& bytes() const { return bytes_; }

private:
    std::vector<uint8_t> bytes_;
};

inline std::vector<uint8_t> bundleOf(const std::vector<std::vector<uint8_t>>& elements)
{
    OscBuilder b;
    b.string("#bundle").word(0).word(1);
    for (const auto& e : elements)
        b.word(uint32_t(e.size())).raw(e);
    return b.bytes();
}

// Sends datagrams to 127.0.0.1:port.
class UdpSender {
public:
    explicit UdpSender(int port)
    {
        fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
        to_.sin_family = AF_INET;
        to_.sin_port = htons(uint16_t(port));
        to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    }
    ~UdpSender() { ::close(fd_); }
    bool send(const std::vector<uint8_t>& bytes)
    {
        return ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) ==
               ssize_t(bytes.size());
    }

private:
    int fd_;
    sockaddr_in to_{};
};

}  // namespace aam::player::test
