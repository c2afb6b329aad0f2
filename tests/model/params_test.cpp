// Appearance parameter text (`aam render --params`, `--params-file`).
#include "error.h"
#include "params.h"
#include "test_support.h"

#include <catch2/catch.hpp>

using namespace aam;

TEST_CASE("parameters separated by commas and spaces parse in order", "[params]")
{
    const Vec c = parseParams("1.5, -2 3,4e-1", "--params");
    REQUIRE(c.size() == 4);
    CHECK(c[0] == 1.5);
    CHECK(c[1] == -2);
    CHECK(c[2] == 3);
    CHECK(c[3] == Approx(0.4));
    CHECK(parseParams("", "--params").size() == 0);
    CHECK(parseParams("  ", "--params").size() == 0);
}

TEST_CASE("a value left out between commas is an error naming its position", "[params][errors]")
{
    // `1,,2` used to read as (1, 2): the 2 moved to the second mode.
    CHECK_THROWS_WITH(parseParams("1,,2", "--params"), Catch::Contains("--params: value 2 is missing"));
    CHECK_THROWS_WITH(parseParams("1, 2, ,3", "--params"), Catch::Contains("value 3 is missing"));
    CHECK_THROWS_WITH(parseParams(",1", "--params"), Catch::Contains("value 1 is missing"));
    CHECK_THROWS_WITH(parseParams("1,2,", "--params"), Catch::Contains("value 3 is missing"));
    CHECK_THROWS_WITH(parseParams("1,x", "--params"), Catch::Contains("value 2 'x' is not a number"));
}

TEST_CASE("a parameter file names the line of a value left out", "[params][errors]")
{
    aam::test::TempDir dir;
    const std::string path = dir.write("c.txt", "0\n# a comment\n1,,2\n");
    CHECK_THROWS_WITH(readParamsFile(path), Catch::Contains(path + ":3: value 2 is missing"));
}
