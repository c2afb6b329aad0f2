// Which senders a network input hears (--stream-allow, --osc-allow): IPv4 ranges, checked
// against each datagram's source address before a byte of it is parsed. A fixed table, no
// allocation; the same names as systemd's IPAddressAllow= where there is one.
//
//   any          every address
//   local        localhost, link-local and private: 127.0.0.0/8, 169.254.0.0/16, 10.0.0.0/8,
//                172.16.0.0/12, 192.168.0.0/16 (the default, and the unit's IPAddressAllow=)
//   localhost    127.0.0.0/8
//   link-local   169.254.0.0/16
//   private      10.0.0.0/8, 172.16.0.0/12, 192.168.0.0/16 (RFC 1918)
//   A.B.C.D      one address;  A.B.C.D/N  a network
//
// Items are comma-separated ("local,100.64.0.0/10").
#pragma once

#include <cstddef>
#include <cstdint>

namespace aam::player {

class SenderAllow {
public:
    static constexpr int kMaxRanges = 32;

    // The default: `local`.
    SenderAllow();
    // Replaces the list with `text`; false (the list unchanged) when an item is not one of the
    // forms above or there are more than kMaxRanges ranges.
    bool parse(const char* text);
    // `address` in network byte order, as in sockaddr_in::sin_addr.s_addr.
    bool allows(std::uint32_t networkOrderAddress) const;
    bool allowsAny() const;
    // The list as given ("local"), for messages.
    const char* text() const { return text_; }

    // A callback for aamrt::host::AvatarStreamSource::setSenderCheck (context: a SenderAllow).
    static bool check(const void* context, std::uint32_t networkOrderAddress)
    {
        return static_cast<const SenderAllow*>(context)->allows(networkOrderAddress);
    }

private:
    struct Range {
        std::uint32_t network, mask;  // host byte order
    };
    Range ranges_[kMaxRanges];
    int count_ = 0;
    char text_[256] = {};
};

// "198.51.100.7" (network byte order in, into `out` of at least 16 bytes).
void formatIpv4(std::uint32_t networkOrderAddress, char* out, std::size_t size);

}  // namespace aam::player
