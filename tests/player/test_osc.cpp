// OSC: the packet parser on hand-made packets, and live input over loopback UDP with packets
// sent by liblo (an independent OSC implementation) when it is available.
#include "osc.h"
#include "osc_packets.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#ifdef AAM_TEST_HAVE_LIBLO
#include <lo/lo.h>
#endif

using namespace aam::player;
using aam::player::test::OscBuilder;
using aam::player::test::UdpSender;
using aam::player::test::bundleOf;

namespace {

ExpressionTable oscSpace()
{
    ExpressionTable space({3.0f, 3.0f, 3.0f, 3.0f});
    space.add("smile", {1.0f, 0.5f, -0.5f, 0.0f});
    return space;
}

// Polls until `count` more targets have arrived or two seconds passed.
int pollFor(OscInput& input, int count)
{
    int taken = 0;
    for (int i = 0; i < 2000 && taken < count; ++i) {
        int r = input.poll();
        REQUIRE(r >= 0);
        taken += r;
        if (taken < count)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return taken;
}

// Polls until `packets` datagrams have been handled or two seconds passed.
void pollPackets(OscInput& input, uint64_t packets)
{
    for (int i = 0; i < 2000 && input.packets() < packets; ++i) {
        REQUIRE(input.poll() >= 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(input.packets() == packets);
}

struct Collected {
    std::vector<std::string> addresses;
    std::vector<std::string> types;
};

void collect(void* context, const OscMessage& m)
{
    auto* c = static_cast<Collected*>(context);
    c->addresses.push_back(m.address);
    c->types.push_back(m.types);
}

}  // namespace

TEST_CASE("osc parser: messages and nested bundles are visited in order")
{
    auto a = OscBuilder().string("/aam/c").string(",fif").float32(0.5f).int32(-2).float32(1.25f).bytes();
    auto b = OscBuilder().string("/aam/expr").string(",sf").string("smile").float32(0.5f).bytes();
    auto packet = bundleOf({a, bundleOf({b}), a});
    Collected got;
    const char* reason = "";
    REQUIRE(parseOscPacket(packet.data(), packet.size(), collect, &got, &reason) == 0);
    REQUIRE(got.addresses.size() == 3);
    CHECK(got.addresses[0] == "/aam/c");
    CHECK(got.types[0] == "fif");
    CHECK(got.addresses[1] == "/aam/expr");
    CHECK(got.addresses[2] == "/aam/c");

    OscMessage message;
    REQUIRE(parseOscPacket(a.data(), a.size(), [](void* m, const OscMessage& msg) { *static_cast<OscMessage*>(m) = msg; },
                           &message, &reason) == 0);
    OscArguments args(message);
    float v;
    REQUIRE(args.takeNumber(&v));
    CHECK(v == 0.5f);
    REQUIRE(args.takeNumber(&v));
    CHECK(v == -2.0f);
    REQUIRE(args.takeNumber(&v));
    CHECK(v == 1.25f);
    CHECK(args.atEnd());
}

TEST_CASE("osc parser: malformed packets are rejected with a reason and visit nothing")
{
    struct Case {
        const char* what;
        std::vector<uint8_t> bytes;
        const char* reason;
    };
    auto good = OscBuilder().string("/aam/c").string(",f").float32(1).bytes();
    auto truncated = good;
    truncated.resize(truncated.size() - 4);
    auto badPadding = good;
    badPadding[7] = 'x';  // "/aam/c\0\0" -> padding byte not zero
    std::vector<uint8_t> tooDeep = good;
    for (int i = 0; i < 9; ++i)
        tooDeep = bundleOf({tooDeep});
    auto lateBad = bundleOf({good, truncated});
    auto oversizedElement = OscBuilder().string("#bundle").word(0).word(1).word(1000).raw(good).bytes();
    std::vector<Case> cases = {
        {"empty", {}, "size is not a positive multiple of 4"},
        {"odd size", {'/', 'a', 0}, "size is not a positive multiple of 4"},
        {"no address", OscBuilder().string("aam").string(",").bytes(),
         "address is not a NUL-terminated, padded string starting with '/'"},
        {"no NUL", {'/', 'a', 'a', 'm'}, "address is not a NUL-terminated, padded string starting with '/'"},
        {"bad padding", badPadding, "address is not a NUL-terminated, padded string starting with '/'"},
        {"no type tags", OscBuilder().string("/aam/c").bytes(), "no type tag string"},
        {"type tags without comma", OscBuilder().string("/aam/c").string("f").float32(1).bytes(), "no type tag string"},
        {"truncated argument", truncated, "argument truncated or of an unknown type"},
        {"unknown type", OscBuilder().string("/aam/c").string(",q").word(0).bytes(),
         "argument truncated or of an unknown type"},
        {"trailing bytes", OscBuilder().string("/aam/c").string(",f").float32(1).word(0).bytes(),
         "bytes after the last argument"},
        {"blob too long", OscBuilder().string("/a").string(",b").word(100).word(0).bytes(),
         "argument truncated or of an unknown type"},
        {"bundle nested too deep", tooDeep, "bundles nested too deep"},
        {"bad element late in a bundle", lateBad, "argument truncated or of an unknown type"},
        {"element larger than packet", oversizedElement, "bundle element larger than the packet"},
        {"unknown # packet", OscBuilder().string("#bungle").word(0).word(0).bytes(), "unknown '#' packet"},
    };
    for (const Case& c : cases) {
        INFO(c.what);
        Collected got;
        const char* reason = "";
        CHECK(parseOscPacket(c.bytes.data(), c.bytes.size(), collect, &got, &reason) == -EBADMSG);
        CHECK(std::string(reason) == c.reason);
        CHECK(got.addresses.empty());
    }
}

TEST_CASE("osc input over loopback UDP: hand-made packets set targets, bad ones are counted")
{
    ExpressionTable space = oscSpace();
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    OscInput input(target, faults);
    Diagnostic diag;
    REQUIRE(input.open("127.0.0.1", 0, diag) == 0);
    REQUIRE(input.port() > 0);
    UdpSender sender(input.port());

    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",fdi").float32(0.5f).float64(-1.5).int32(2).bytes()));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 0.5f);
    CHECK(target.values()[1] == -1.5f);
    CHECK(target.values()[2] == 2.0f);
    CHECK(target.values()[3] == 0.0f);

    // Each bad packet is counted once under its kind; the target does not move.
    uint64_t before = input.packets();
    REQUIRE(sender.send(OscBuilder().string("/aam/x").string(",f").float32(1).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",s").string("no").bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",").bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",fffff").float32(1).float32(1).float32(1).float32(1).float32(1).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",f").float32(std::nanf("")).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",d").float64(1e300).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/expr").string(",sf").string("frown").float32(1).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/expr").string(",f").float32(1).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",f").bytes()));  // truncated
    REQUIRE(sender.send(std::vector<uint8_t>(6000, 0)));                        // too large
    pollPackets(input, before + 10);
    CHECK(faults.count(Fault::OscUnknownAddress) == 1);
    CHECK(faults.count(Fault::OscBadArguments) == 3);
    CHECK(faults.count(Fault::TooManyValues) == 1);
    CHECK(faults.count(Fault::NonFinite) == 2);
    CHECK(faults.count(Fault::UnknownExpression) == 1);
    CHECK(faults.count(Fault::OscMalformed) == 1);
    CHECK(faults.count(Fault::OscTooLarge) == 1);
    CHECK(target.updates() == 1);
    CHECK(target.values()[0] == 0.5f);

    // Out-of-range values are clamped; an expression without weight has weight 1.
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",ff").float32(9).float32(-9).bytes()));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 3.0f);
    CHECK(target.values()[1] == -3.0f);
    REQUIRE(sender.send(OscBuilder().string("/aam/expr").string(",s").string("smile").bytes()));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 1.0f);
    CHECK(target.values()[2] == -0.5f);
}

TEST_CASE("osc input: /aam/head turns the head and keeps the expression, /aam/c keeps the head")
{
    ExpressionTable space({1.0f, 2.0f, 3.0f, 90.0f, 90.0f, 90.0f}, {}, 3);
    space.add("smile", {0.5f, 1.0f, -1.0f});
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    OscInput input(target, faults);
    Diagnostic diag;
    REQUIRE(input.open("127.0.0.1", 0, diag) == 0);
    UdpSender sender(input.port());

    REQUIRE(sender.send(OscBuilder().string("/aam/expr").string(",s").string("smile").bytes()));
    REQUIRE(pollFor(input, 1) == 1);
    REQUIRE(sender.send(OscBuilder().string("/aam/head").string(",fff").float32(25).float32(-10).float32(5).bytes()));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[1] == 1.0f);  // still the smile
    CHECK(target.values()[3] == 25.0f);
    CHECK(target.values()[4] == -10.0f);
    CHECK(target.values()[5] == 5.0f);
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",ff").float32(0.5f).float32(-1).bytes()));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 0.5f);
    CHECK(target.values()[2] == 0.0f);
    CHECK(target.values()[3] == 25.0f);  // the head stays turned
    REQUIRE(sender.send(OscBuilder().string("/aam/head").string(",i").int32(-15).bytes()));  // yaw alone
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 0.5f);
    CHECK(target.values()[3] == -15.0f);
    CHECK(target.values()[4] == 0.0f);

    const uint64_t before = input.packets();
    REQUIRE(sender.send(OscBuilder().string("/aam/head").string(",").bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/head").string(",ffff").float32(1).float32(1).float32(1).float32(1).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/head").string(",f").float32(std::nanf("")).bytes()));
    REQUIRE(sender.send(OscBuilder().string("/aam/c").string(",ffff").float32(1).float32(1).float32(1).float32(1).bytes()));
    pollPackets(input, before + 4);
    CHECK(faults.count(Fault::OscBadArguments) == 2);
    CHECK(faults.count(Fault::NonFinite) == 1);
    CHECK(faults.count(Fault::TooManyValues) == 1);
    CHECK(target.values()[3] == -15.0f);

    // A model without a 3D shape has no head to turn.
    ExpressionTable flat = oscSpace();
    LiveTarget flat_target(flat);
    OscInput flat_input(flat_target, faults);
    REQUIRE(flat_input.open("127.0.0.1", 0, diag) == 0);
    UdpSender flat_sender(flat_input.port());
    REQUIRE(flat_sender.send(OscBuilder().string("/aam/head").string(",f").float32(20).bytes()));
    pollPackets(flat_input, 1);
    CHECK(faults.count(Fault::NoHeadPose) == 1);
    CHECK_FALSE(flat_target.hasTarget());
}

TEST_CASE("osc input: the port is configurable and a taken port is a clear error")
{
    ExpressionTable space = oscSpace();
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    OscInput first(target, faults), second(target, faults);
    Diagnostic diag;
    REQUIRE(first.open("127.0.0.1", 0, diag) == 0);
    int port = first.port();
    CHECK(second.open("127.0.0.1", port, diag) == -EADDRINUSE);
    CHECK(std::string(diag.text) ==
          "cannot listen for OSC on 127.0.0.1:" + std::to_string(port) + ": Address already in use");
    CHECK(second.open("localhost", 9000, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "'localhost' for OSC is not an IPv4 address");
    CHECK(second.open("127.0.0.1", 70000, diag) == -EINVAL);
}

TEST_CASE("osc input: a sender --osc-allow does not name is counted and not parsed")
{
    ExpressionTable space = oscSpace();
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    OscInput input(target, faults);
    Diagnostic diag;
    REQUIRE(input.open("127.0.0.1", 0, diag) == 0);
    UdpSender sender(input.port());
    const auto smile = OscBuilder().string("/aam/expr").string(",sf").string("smile").float32(1).bytes();

    // The default (`local`) hears loopback.
    REQUIRE(sender.send(smile));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.updates() == 1);

    // A list without loopback: the packet is counted as not allowed, the target stays.
    SenderAllow only_lan;
    REQUIRE(only_lan.parse("192.168.0.0/16,10.1.2.3"));
    input.setAllow(only_lan);
    REQUIRE(sender.send(smile));
    pollPackets(input, 2);
    CHECK(faults.count(Fault::OscSenderNotAllowed) == 1);
    CHECK(faults.count(Fault::OscMalformed) == 0);
    CHECK(target.updates() == 1);

    SenderAllow any;
    REQUIRE(any.parse("any"));
    input.setAllow(any);
    REQUIRE(sender.send(smile));
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.updates() == 2);
}

#ifdef AAM_TEST_HAVE_LIBLO
TEST_CASE("osc input over loopback UDP: packets sent by liblo")
{
    ExpressionTable space = oscSpace();
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    OscInput input(target, faults);
    Diagnostic diag;
    REQUIRE(input.open("127.0.0.1", 0, diag) == 0);
    std::string port = std::to_string(input.port());
    lo_address to = lo_address_new("127.0.0.1", port.c_str());
    REQUIRE(to);

    REQUIRE(lo_send(to, "/aam/c", "fff", 0.25f, -0.75f, 1.5f) > 0);
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 0.25f);
    CHECK(target.values()[1] == -0.75f);
    CHECK(target.values()[2] == 1.5f);
    CHECK(target.values()[3] == 0.0f);

    REQUIRE(lo_send(to, "/aam/expr", "sf", "smile", 0.5f) > 0);
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 0.5f);
    CHECK(target.values()[1] == 0.25f);
    CHECK(target.values()[2] == -0.25f);

    REQUIRE(lo_send(to, "/aam/c", "id", 2, -1.0) > 0);
    REQUIRE(pollFor(input, 1) == 1);
    CHECK(target.values()[0] == 2.0f);
    CHECK(target.values()[1] == -1.0f);

    // A bundle of two messages: both are taken, the later one wins.
    lo_bundle bundle = lo_bundle_new(LO_TT_IMMEDIATE);
    lo_message first = lo_message_new();
    lo_message_add_float(first, 1.0f);
    lo_message second = lo_message_new();
    lo_message_add_string(second, "smile");
    lo_message_add_float(second, -1.0f);
    lo_bundle_add_message(bundle, "/aam/c", first);
    lo_bundle_add_message(bundle, "/aam/expr", second);
    REQUIRE(lo_send_bundle(to, bundle) > 0);
    REQUIRE(pollFor(input, 2) == 2);
    CHECK(target.values()[0] == -1.0f);
    CHECK(target.values()[1] == -0.5f);
    lo_bundle_free_recursive(bundle);

    // A liblo message to an unknown address is counted, not taken.
    REQUIRE(lo_send(to, "/other", "f", 1.0f) > 0);
    uint64_t packets = input.packets();
    pollPackets(input, packets + 1);
    CHECK(faults.count(Fault::OscUnknownAddress) == 1);
    CHECK(faults.total() == 1);
    lo_address_free(to);
}
#endif
