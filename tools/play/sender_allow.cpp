#include "sender_allow.h"

#include <arpa/inet.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace aam::player {

namespace {

constexpr std::uint32_t ip(unsigned a, unsigned b, unsigned c, unsigned d)
{
    return (std::uint32_t(a) << 24) | (std::uint32_t(b) << 16) | (std::uint32_t(c) << 8) | std::uint32_t(d);
}

constexpr std::uint32_t maskOf(int bits) { return bits == 0 ? 0u : ~std::uint32_t(0) << (32 - bits); }

struct Named {
    const char* name;
    std::uint32_t network;
    int bits;
};

// Several entries under one name are that name's ranges.
constexpr Named kNamed[] = {
    {"any", 0, 0},
    {"localhost", ip(127, 0, 0, 0), 8},
    {"link-local", ip(169, 254, 0, 0), 16},
    {"private", ip(10, 0, 0, 0), 8},
    {"private", ip(172, 16, 0, 0), 12},
    {"private", ip(192, 168, 0, 0), 16},
    {"local", ip(127, 0, 0, 0), 8},
    {"local", ip(169, 254, 0, 0), 16},
    {"local", ip(10, 0, 0, 0), 8},
    {"local", ip(172, 16, 0, 0), 12},
    {"local", ip(192, 168, 0, 0), 16},
};

// "A.B.C.D" or "A.B.C.D/N" with nothing else.
bool parseCidr(const char* item, std::uint32_t* network, int* bits)
{
    char address[32];
    const char* slash = std::strchr(item, '/');
    const std::size_t length = slash ? std::size_t(slash - item) : std::strlen(item);
    if (length == 0 || length >= sizeof address)
        return false;
    std::memcpy(address, item, length);
    address[length] = '\0';
    in_addr parsed{};
    if (inet_pton(AF_INET, address, &parsed) != 1)
        return false;
    *bits = 32;
    if (slash) {
        const char* digits = slash + 1;
        if (*digits < '0' || *digits > '9' || std::strlen(digits) > 2)
            return false;
        char* end = nullptr;
        const long n = std::strtol(digits, &end, 10);
        if (*end != '\0' || n < 0 || n > 32)
            return false;
        *bits = int(n);
    }
    *network = ntohl(parsed.s_addr);
    return true;
}

}  // namespace

SenderAllow::SenderAllow() { parse("local"); }

bool SenderAllow::parse(const char* text)
{
    if (!text || std::strlen(text) >= sizeof text_)
        return false;
    Range ranges[kMaxRanges];
    int count = 0;
    const char* at = text;
    while (true) {
        const char* comma = std::strchr(at, ',');
        std::size_t length = comma ? std::size_t(comma - at) : std::strlen(at);
        while (length > 0 && (*at == ' ' || *at == '\t')) {
            ++at;
            --length;
        }
        while (length > 0 && (at[length - 1] == ' ' || at[length - 1] == '\t'))
            --length;
        char item[64];
        if (length == 0 || length >= sizeof item)
            return false;
        std::memcpy(item, at, length);
        item[length] = '\0';
        bool named = false;
        for (const Named& n : kNamed) {
            if (std::strcmp(n.name, item) != 0)
                continue;
            if (count == kMaxRanges)
                return false;
            ranges[count++] = {n.network & maskOf(n.bits), maskOf(n.bits)};
            named = true;
        }
        if (!named) {
            std::uint32_t network = 0;
            int bits = 0;
            if (!parseCidr(item, &network, &bits) || count == kMaxRanges)
                return false;
            ranges[count++] = {network & maskOf(bits), maskOf(bits)};
        }
        if (!comma)
            break;
        at = comma + 1;
    }
    std::memcpy(ranges_, ranges, sizeof(Range) * std::size_t(count));
    count_ = count;
    std::snprintf(text_, sizeof text_, "%s", text);
    return true;
}

bool SenderAllow::allows(std::uint32_t networkOrderAddress) const
{
    const std::uint32_t address = ntohl(networkOrderAddress);
    for (int i = 0; i < count_; ++i)
        if ((address & ranges_[i].mask) == ranges_[i].network)
            return true;
    return false;
}

bool SenderAllow::allowsAny() const
{
    for (int i = 0; i < count_; ++i)
        if (ranges_[i].mask == 0)
            return true;
    return false;
}

void formatIpv4(std::uint32_t networkOrderAddress, char* out, std::size_t size)
{
    in_addr a{};
    a.s_addr = networkOrderAddress;
    if (!inet_ntop(AF_INET, &a, out, socklen_t(size)) && size > 0)
        out[0] = '\0';
}

}  // namespace aam::player
