// Keyframe scripts: parsing, errors naming file and line, interpolation values, expressions.
#include "keyframe_script.h"
#include "test_helpers.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

using namespace aam::player;

namespace {

// Three parameters limited to +-3, with two expressions.
ExpressionTable scriptSpace()
{
    ExpressionTable space({3.0f, 3.0f, 3.0f});
    space.add("smile", {1.0f, -0.5f, 0.25f});
    space.add("surprise", {-2.0f, 1.0f});
    return space;
}

std::string parseError(const std::string& text)
{
    ExpressionTable space = scriptSpace();
    KeyframeScript script;
    Diagnostic diag;
    int r = script.parse(text.data(), text.size(), "face.script", space, Interpolation::Linear, diag);
    REQUIRE(r == -EINVAL);
    return diag.text;
}

}  // namespace

TEST_CASE("script: c vectors and expressions with weights become keyframes")
{
    ExpressionTable space = scriptSpace();
    std::string text =
        "# greeting\n"
        "0.0 neutral\n"
        "1.5 smile 0.8\n"
        "3.0 surprise   # weight 1\n"
        "4.0 0.5, -1.0 0.2\n"
        "5 0.1\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "s", space, Interpolation::Linear, diag) == 0);
    REQUIRE(script.keyframeCount() == 5);
    CHECK(script.duration() == 5.0);
    float c[3];
    script.evaluate(0.0, c);
    CHECK(c[0] == 0.0f);
    CHECK(c[1] == 0.0f);
    script.evaluate(1.5, c);
    CHECK(c[0] == Approx(0.8));
    CHECK(c[1] == Approx(-0.4));
    CHECK(c[2] == Approx(0.2));
    script.evaluate(3.0, c);
    CHECK(c[0] == Approx(-2.0));
    CHECK(c[1] == Approx(1.0));
    CHECK(c[2] == 0.0f);  // shorter expressions are padded with zeros
    script.evaluate(4.0, c);
    CHECK(c[0] == Approx(0.5));
    CHECK(c[1] == Approx(-1.0));
    CHECK(c[2] == Approx(0.2));
    script.evaluate(5.0, c);
    CHECK(c[0] == Approx(0.1));
    CHECK(c[1] == 0.0f);  // missing values are zeros
}

TEST_CASE("script: linear interpolation is exact between keyframes and holds outside")
{
    ExpressionTable space({3.0f, 3.0f});
    std::string text = "1.0 0 2\n3.0 1 -2\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "s", space, Interpolation::Linear, diag) == 0);
    float c[2];
    script.evaluate(0.0, c);  // before the first keyframe: hold it
    CHECK(c[0] == 0.0f);
    CHECK(c[1] == 2.0f);
    script.evaluate(1.5, c);  // u = 0.25
    CHECK(c[0] == Approx(0.25));
    CHECK(c[1] == Approx(1.0));
    script.evaluate(2.0, c);  // u = 0.5
    CHECK(c[0] == Approx(0.5));
    CHECK(c[1] == Approx(0.0).margin(1e-6));
    script.evaluate(10.0, c);  // after the last: hold it
    CHECK(c[0] == 1.0f);
    CHECK(c[1] == -2.0f);
    script.evaluate(std::nan(""), c);  // a NaN time holds the first keyframe, no UB
    CHECK(c[0] == 0.0f);
}

TEST_CASE("script: smooth interpolation follows 3u^2 - 2u^3 and per-line keywords override")
{
    ExpressionTable space({3.0f});
    std::string text =
        "interpolation smooth\n"
        "0 0\n"
        "2 1 linear\n"  // the segment 2..4 is linear
        "4 0\n"
        "6 1\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "s", space, Interpolation::Linear, diag) == 0);
    float c[1];
    script.evaluate(0.5, c);  // u = 0.25 -> 0.15625
    CHECK(c[0] == Approx(0.15625));
    script.evaluate(1.0, c);  // u = 0.5 -> 0.5
    CHECK(c[0] == Approx(0.5));
    script.evaluate(1.5, c);  // u = 0.75 -> 0.84375
    CHECK(c[0] == Approx(0.84375));
    script.evaluate(2.5, c);  // linear from 1 to 0: u = 0.25 -> 0.75
    CHECK(c[0] == Approx(0.75));
    script.evaluate(4.5, c);  // smooth again (the directive): 0.15625
    CHECK(c[0] == Approx(0.15625));
}

TEST_CASE("script: the default interpolation applies when the script names none")
{
    ExpressionTable space({3.0f});
    std::string text = "0 0\n1 1\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "s", space, Interpolation::Smooth, diag) == 0);
    float c[1];
    script.evaluate(0.25, c);
    CHECK(c[0] == Approx(0.15625));
}

TEST_CASE("script: loop repeats with the last keyframe's time as period")
{
    ExpressionTable space({3.0f});
    std::string text = "loop\n0 0\n2 2\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "s", space, Interpolation::Linear, diag) == 0);
    CHECK(script.loops());
    float c[1];
    script.evaluate(2.5, c);
    CHECK(c[0] == Approx(0.5));
    script.evaluate(7.0, c);  // 7 mod 2 = 1
    CHECK(c[0] == Approx(1.0));
}

TEST_CASE("script: errors name the file and the line")
{
    CHECK(parseError("0 neutral\nabc smile\n") == "face.script:2: expected 'TIME TARGET', 'abc' is not a time");
    CHECK(parseError("0 neutral\n\n1 frown 0.5\n") == "face.script:3: unknown expression 'frown'");
    CHECK(parseError("1 neutral\n0.5 smile\n") == "face.script:2: time 0.5 is not after the previous keyframe (1)");
    CHECK(parseError("1 neutral\n1 smile\n") == "face.script:2: time 1 is not after the previous keyframe (1)");
    CHECK(parseError("0 1 2 3 4\n") == "face.script:1: more values than the model has parameters '4'");
    CHECK(parseError("0 1 x 3\n") == "face.script:1: not a number 'x'");
    CHECK(parseError("0 1 nan\n") == "face.script:1: NaN or infinite value 'nan'");
    CHECK(parseError("0 smile lots\n") == "face.script:1: expression weight is not a number 'lots'");
    CHECK(parseError("0 smile 1 2\n") == "face.script:1: text after 'name weight' '2'");
    CHECK(parseError("-1 smile\n") == "face.script:1: time -1 must be finite and not negative");
    CHECK(parseError("inf smile\n") == "face.script:1: time inf must be finite and not negative");
    CHECK(parseError("2\n") == "face.script:1: keyframe at 2 has no target");
    CHECK(parseError("interpolation cubic\n0 0\n") == "face.script:1: interpolation 'cubic' is not linear or smooth");
    CHECK(parseError("loop now\n") == "face.script:1: 'loop' takes no arguments");
    CHECK(parseError("# nothing\n\n") == "face.script: script has no keyframes");
    CHECK(parseError("loop\n0 smile\n") == "face.script: 'loop' needs a last keyframe after time 0");
    CHECK(parseError(std::string("0 smile\n1 sm\0le\n", 17)) == "face.script:2: NUL byte in script");
}

TEST_CASE("script: load reads a file and reports a missing one")
{
    aam::player::test::TempDir dir;
    ExpressionTable space = scriptSpace();
    KeyframeScript script;
    Diagnostic diag;
    std::string path = dir.file("wave.script");
    aam::player::test::writeText(path, "0 neutral\n1 smile\n");
    REQUIRE(script.load(path.c_str(), space, Interpolation::Linear, diag) == 0);
    CHECK(script.keyframeCount() == 2);

    std::string missing = dir.file("missing.script");
    CHECK(script.load(missing.c_str(), space, Interpolation::Linear, diag) == -ENOENT);
    CHECK(std::string(diag.text) == missing + ": cannot open script: No such file or directory");
}

TEST_CASE("script: a model's own neutral expression is used instead of zeros")
{
    ExpressionTable space({3.0f, 3.0f});
    space.add("neutral", {0.5f, 0.25f});
    std::string text = "0 neutral 2\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "s", space, Interpolation::Linear, diag) == 0);
    float c[2];
    script.evaluate(0, c);
    CHECK(c[0] == Approx(1.0));
    CHECK(c[1] == Approx(0.5));
}

TEST_CASE("firmware-config: the example idle script parses for a model of three modes")
{
    std::string root = std::filesystem::path(AAM_DATA_DIR).parent_path().string();
    std::string path = root + "/firmware-config/examples/idle.script";
    // A model whose first mode has sd 23.7 (as the issue's): the script's 1.5 is in sd.
    ExpressionTable space({71.1f, 30.0f, 15.0f}, {23.7f, 10.0f, 5.0f});
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.load(path.c_str(), space, Interpolation::Linear, diag) == 0);
    CHECK(script.loops());
    CHECK(script.duration() == 6.0);
    float c[3];
    script.evaluate(7.5, c);  // 7.5 mod 6 = 1.5: the second keyframe
    CHECK(c[0] == Approx(1.5 * 23.7));
    script.evaluate(3.0, c);
    CHECK(c[0] == Approx(-1.2 * 23.7));
    CHECK(c[1] == Approx(1.0 * 10.0));
}

TEST_CASE("script: values in standard deviations, by suffix or by 'units sd'")
{
    ExpressionTable space({60.0f, 30.0f, 15.0f}, {20.0f, 10.0f, 5.0f});
    space.add("smile", {4.0f, -2.0f, 1.0f});
    const std::string text = "0 1.5sd -0.5 2sd\n"  // c units by default: only the suffixed values scale
                             "units sd\n"
                             "1 1.5 -0.5\n"        // now every number is in sd
                             "2 smile 0.5\n"       // an expression's weight is not a number of c
                             "units c\n"
                             "3 7 1sd\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "sd.script", space, Interpolation::Linear, diag) == 0);
    float c[3];
    script.evaluate(0, c);
    CHECK(c[0] == Approx(30.0));
    CHECK(c[1] == Approx(-0.5));
    CHECK(c[2] == Approx(10.0));
    script.evaluate(1, c);
    CHECK(c[0] == Approx(30.0));
    CHECK(c[1] == Approx(-5.0));
    CHECK(c[2] == Approx(0.0));
    script.evaluate(2, c);
    CHECK(c[0] == Approx(2.0));
    CHECK(c[1] == Approx(-1.0));
    script.evaluate(3, c);
    CHECK(c[0] == Approx(7.0));
    CHECK(c[1] == Approx(10.0));

    const std::string bad = "units stddev\n0 1\n";
    CHECK(script.parse(bad.data(), bad.size(), "bad.script", space, Interpolation::Linear, diag) < 0);
    CHECK(std::string(diag.text).find("bad.script:1: units 'stddev'") != std::string::npos);
    const std::string badNumber = "0 1.5sdx\n";
    CHECK(script.parse(badNumber.data(), badNumber.size(), "n.script", space, Interpolation::Linear, diag) < 0);
}

TEST_CASE("script: a head pose in degrees moves between keyframes with the expression, whatever the units")
{
    ExpressionTable space({3.0f, 3.0f, 3.0f, 90.0f, 90.0f, 90.0f}, {}, 3);
    space.add("smile", {1.0f, -0.5f, 0.25f});
    std::string text =
        "units sd\n"
        "0 neutral\n"
        "2 smile head 30 -10\n"
        "4 1 0 0 head -30 0 6\n";
    KeyframeScript script;
    Diagnostic diag;
    REQUIRE(script.parse(text.data(), text.size(), "turn.script", space, Interpolation::Linear, diag) == 0);
    float c[6];
    script.evaluate(1.0, c);  // half way from the mean, straight on, to the smile turned 30
    CHECK(c[0] == Approx(0.5));
    CHECK(c[3] == Approx(15.0));
    CHECK(c[4] == Approx(-5.0));
    script.evaluate(3.0, c);
    CHECK(c[0] == Approx(1.0));  // 1 sd (the sd is a third of the limit) half way from 1
    CHECK(c[3] == Approx(0.0));   // degrees, not sd
    CHECK(c[5] == Approx(3.0));

    ExpressionTable flat({3.0f, 3.0f, 3.0f});
    KeyframeScript refused;
    const std::string turned = "0 neutral\n1 smile head 20\n";
    REQUIRE(refused.parse(turned.data(), turned.size(), "turn.script", flat, Interpolation::Linear, diag) == -EINVAL);
    CHECK(std::string(diag.text).find("turn.script:2") != std::string::npos);
    CHECK(std::string(diag.text).find("3D shape") != std::string::npos);
}
