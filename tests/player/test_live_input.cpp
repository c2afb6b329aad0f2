// Live input on a file descriptor (stdin), clamping, smoothing and the fault log.
#include "live_target.h"
#include "stdin_input.h"
#include "test_helpers.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <unistd.h>

using namespace aam::player;

namespace {

ExpressionTable liveSpace()
{
    ExpressionTable space({1.0f, 2.0f, 3.0f});
    space.add("smile", {0.5f, 1.0f, -1.0f});
    return space;
}

// A pipe standing in for stdin; the write end is closed by closeWriter() or at the end.
struct Pipe {
    int fds[2] = {-1, -1};
    Pipe() { REQUIRE(::pipe(fds) == 0); }
    ~Pipe()
    {
        closeWriter();
        ::close(fds[0]);
    }
    void write(const std::string& s) { REQUIRE(::write(fds[1], s.data(), s.size()) == ssize_t(s.size())); }
    void closeWriter()
    {
        if (fds[1] >= 0)
            ::close(fds[1]);
        fds[1] = -1;
    }
};

int countLines(std::FILE* log)
{
    std::fflush(log);
    std::rewind(log);
    int lines = 0;
    for (int ch; (ch = std::fgetc(log)) != EOF;)
        lines += ch == '\n';
    return lines;
}

}  // namespace

TEST_CASE("stdin: lines of numbers and named expressions become targets")
{
    ExpressionTable space = liveSpace();
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    Pipe pipe;
    LineInput input(pipe.fds[0], "stdin", target, faults);
    CHECK(input.poll() == 0);  // nothing yet: no blocking
    CHECK_FALSE(target.hasTarget());

    pipe.write("0.25 -0.5, 1\n");
    CHECK(input.poll() == 1);
    REQUIRE(target.hasTarget());
    CHECK(target.values()[0] == 0.25f);
    CHECK(target.values()[1] == -0.5f);
    CHECK(target.values()[2] == 1.0f);

    pipe.write("smile 0.5\n# a comment\n\n");
    CHECK(input.poll() == 1);
    CHECK(target.values()[0] == 0.25f);
    CHECK(target.values()[1] == 0.5f);
    CHECK(target.values()[2] == -0.5f);

    // A line split over two reads is joined.
    pipe.write("0.1 0.");
    CHECK(input.poll() == 0);
    pipe.write("2\n");
    CHECK(input.poll() == 1);
    CHECK(target.values()[1] == Approx(0.2f));
    CHECK(target.values()[2] == 0.0f);  // padded

    // A last line without newline counts at end of input.
    pipe.write("-0.75");
    pipe.closeWriter();
    CHECK(input.poll() == 0);
    CHECK(input.poll() == 1);
    CHECK(input.atEnd());
    CHECK(target.values()[0] == -0.75f);
    CHECK(faults.total() == 0);
}

TEST_CASE("stdin: values are clamped to the model's limits")
{
    ExpressionTable space = liveSpace();
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    LineInput input(-1, "stdin", target, faults);
    std::string line = "5 -7 2.5\n";
    CHECK(input.feed(line.data(), line.size()) == 1);
    CHECK(target.values()[0] == 1.0f);
    CHECK(target.values()[1] == -2.0f);
    CHECK(target.values()[2] == 2.5f);
    CHECK(target.clampedValues() == 2);
    std::string heavy = "smile 10\n";  // 5, 10, -10 -> clamped to 1, 2, -3
    CHECK(input.feed(heavy.data(), heavy.size()) == 1);
    CHECK(target.values()[0] == 1.0f);
    CHECK(target.values()[1] == 2.0f);
    CHECK(target.values()[2] == -3.0f);
}

TEST_CASE("stdin: malformed lines are counted, logged once per kind and skipped")
{
    ExpressionTable space = liveSpace();
    LiveTarget target(space);
    std::FILE* log = std::tmpfile();
    REQUIRE(log);
    FaultCounter faults(log);
    LineInput input(-1, "stdin", target, faults);
    std::string good = "0.5 0.5 0.5\n";
    input.feed(good.data(), good.size());
    std::string bad =
        "0.1 abc\n"
        "0.1 x2\n"          // same kind again: counted, not logged
        "1 2 3 4\n"         // too many values
        "frown 1\n"         // unknown expression
        "smile much\n"      // bad weight
        "smile 1 2\n"       // extra tokens
        "0.1 nan\n"         // non-finite
        "0.2 inf\n"
        "0.3 1e40\n"       // beyond float range: infinite, not "not a number"
        "garbage here\n"   // an unknown name, not a bad weight
        "1,,2\n"           // an empty value: not read as 1,2
        ",1\n";
    CHECK(input.feed(bad.data(), bad.size()) == 0);
    std::string longLine(3000, '1');
    longLine += "\n";
    CHECK(input.feed(longLine.data(), longLine.size()) == 0);
    // The target is still the last good one.
    CHECK(target.values()[0] == 0.5f);
    CHECK(target.updates() == 1);
    CHECK(faults.count(Fault::BadNumber) == 2);
    CHECK(faults.count(Fault::TooManyValues) == 1);
    CHECK(faults.count(Fault::UnknownExpression) == 2);
    CHECK(faults.count(Fault::BadWeight) == 1);
    CHECK(faults.count(Fault::ExtraTokens) == 1);
    CHECK(faults.count(Fault::NonFinite) == 3);
    CHECK(faults.count(Fault::EmptyValue) == 2);
    CHECK(faults.count(Fault::LineTooLong) == 1);
    CHECK(faults.total() == 13);
    CHECK(countLines(log) == 8);  // one log line per kind
    // After an overlong line, the next line is read normally.
    std::string after = "0.3\n";
    CHECK(input.feed(after.data(), after.size()) == 1);
    CHECK(target.values()[0] == Approx(0.3f));
    std::fclose(log);
}

TEST_CASE("smoothing: exponential approach with the configured time constant")
{
    const double tau = 0.1, dt = 1.0 / 30;
    Smoother smoother(2, tau, dt);
    const double alpha = 1 - std::exp(-dt / tau);
    CHECK(smoother.alpha() == Approx(alpha));
    float start[2] = {0, 1};
    smoother.reset(start);
    float target[2] = {1, -1};
    const float* v = nullptr;
    for (int k = 1; k <= 10; ++k) {
        v = smoother.step(target);
        double remaining = std::pow(1 - alpha, k);
        CHECK(v[0] == Approx(1 - remaining).epsilon(1e-5));
        CHECK(v[1] == Approx(-1 + 2 * remaining).epsilon(1e-5));
    }
    // The same time constant at another frame rate reaches the same point at the same time.
    Smoother fast(1, tau, dt / 4);
    fast.reset(start);
    const float* w = nullptr;
    for (int k = 0; k < 40; ++k)
        w = fast.step(target);
    CHECK(w[0] == Approx(v[0]).epsilon(1e-4));

    Smoother none(1, 0.0, dt);  // no smoothing: jump
    none.reset(start);
    CHECK(none.step(target)[0] == 1.0f);
}

TEST_CASE("clamping: NaN becomes 0 and infinities the limits")
{
    ExpressionTable space = liveSpace();
    float c[3] = {std::nanf(""), INFINITY, -INFINITY};
    CHECK(clampToSpace(space, c) == 3);
    CHECK(c[0] == 0.0f);
    CHECK(c[1] == 2.0f);
    CHECK(c[2] == -3.0f);
    float ok[3] = {0.5f, -2.0f, 3.0f};
    CHECK(clampToSpace(space, ok) == 0);
}

TEST_CASE("stdin: 'head YAW PITCH ROLL' turns the head of a model with a 3D shape, and only of one")
{
    // Three modes, then the head's yaw, pitch and roll (degrees, limit 90).
    ExpressionTable space({1.0f, 2.0f, 3.0f, 90.0f, 90.0f, 90.0f}, {}, 3);
    space.add("smile", {0.5f, 1.0f, -1.0f});
    LiveTarget target(space);
    FaultCounter faults(nullptr);
    LineInput input(-1, "stdin", target, faults);
    auto feed = [&](std::string line) { return input.feed(line.data(), line.size()); };

    CHECK(feed("smile 0.5 head 20 -5 3\n") == 1);
    CHECK(target.values()[1] == 0.5f);
    CHECK(target.values()[3] == 20.0f);
    CHECK(target.values()[4] == -5.0f);
    CHECK(target.values()[5] == 3.0f);
    CHECK(feed("0.25 -0.5 head -30\n") == 1);  // pitch and roll left out: 0
    CHECK(target.values()[0] == 0.25f);
    CHECK(target.values()[2] == 0.0f);
    CHECK(target.values()[3] == -30.0f);
    CHECK(target.values()[4] == 0.0f);
    CHECK(feed("head 10 0 0\n") == 1);  // the mean face, turned
    CHECK(target.values()[0] == 0.0f);
    CHECK(target.values()[3] == 10.0f);
    CHECK(feed("smile\n") == 1);  // without a clause: straight at the camera
    CHECK(target.values()[3] == 0.0f);
    CHECK(feed("head 200\n") == 1);  // clamped to the limit
    CHECK(target.values()[3] == 90.0f);
    CHECK(faults.total() == 0);

    const uint64_t updates = target.updates();
    CHECK(feed("smile head\n") == 0);
    CHECK(feed("head 1 2 3 4\n") == 0);
    CHECK(feed("head ten\n") == 0);
    CHECK(feed("1 2 3 4\n") == 0);  // a c value where the head's values are: too many
    CHECK(faults.count(Fault::BadHeadPose) == 3);
    CHECK(faults.count(Fault::TooManyValues) == 1);
    CHECK(target.updates() == updates);

    ExpressionTable flat({1.0f, 2.0f, 3.0f});
    LiveTarget flat_target(flat);
    LineInput flat_input(-1, "stdin", flat_target, faults);
    std::string turned = "0.5 head 20\n";
    CHECK(flat_input.feed(turned.data(), turned.size()) == 0);
    CHECK(faults.count(Fault::NoHeadPose) == 1);
}
