// OutputFile against every kind of target it meets: a new name, a regular file (replaced
// atomically, permissions kept), a symlink and a chain of them (the target replaced, the link
// kept), a dangling link, a FIFO and a character device (written through, never replaced),
// a folder (refused), and write failures (the target keeps what it had).
#include "fifo_reader.h"
#include "output_file.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using aam::output::OutputFile;
using aam::output::WriteMode;

namespace {

struct TempDir {
    TempDir() : path(fs::temp_directory_path() / ("aam-output-test-" + std::to_string(::getpid())))
    {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    fs::path path;
};

std::string readText(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

bool writeWhole(const fs::path& path, const std::string& text)
{
    char error[512];
    return aam::output::writeFile(path.c_str(), text.data(), text.size(), error, sizeof error);
}

// Only the folder's own entries, hidden temporaries included.
std::size_t entries(const fs::path& dir)
{
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}



}  // namespace

TEST_CASE("output file: a new name and a regular file are replaced only when complete", "[output]")
{
    TempDir t;
    const fs::path file = t.path / "out.bin";
    REQUIRE(writeWhole(file, "first"));
    CHECK(readText(file) == "first");
    REQUIRE(::chmod(file.c_str(), 0640) == 0);

    OutputFile out;
    REQUIRE(out.open(file.c_str()));
    CHECK(out.mode() == WriteMode::Replace);
    REQUIRE(out.write("second", 6));
    CHECK(readText(file) == "first");  // not yet: the bytes are in the temporary
    CHECK(entries(t.path) == 2);
    REQUIRE(out.commit());
    CHECK(readText(file) == "second");
    CHECK((fs::status(file).permissions() & fs::perms::all) ==
          (fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read));
    CHECK(entries(t.path) == 1);

    REQUIRE(out.open(file.c_str()));
    REQUIRE(out.write("third", 5));
    out.abandon();
    CHECK(readText(file) == "second");
    CHECK(entries(t.path) == 1);
}

TEST_CASE("output file: a symlink stays a link and its target is replaced", "[output]")
{
    TempDir t;
    const fs::path real = t.path / "real.bin", link = t.path / "link.bin", chain = t.path / "chain.bin";
    writeText(real, "old");
    fs::create_symlink("real.bin", link);   // relative, as ln -s makes them
    fs::create_symlink(link, chain);        // absolute, to the other link
    REQUIRE(writeWhole(link, "via link"));
    CHECK(fs::is_symlink(link));
    CHECK(readText(real) == "via link");
    REQUIRE(writeWhole(chain, "via chain"));
    CHECK(fs::is_symlink(chain));
    CHECK(fs::is_symlink(link));
    CHECK(readText(real) == "via chain");
    CHECK(entries(t.path) == 3);

    // A dangling link: its target is created.
    fs::create_directories(t.path / "sub");
    fs::create_symlink("sub/new.bin", t.path / "dangling");
    REQUIRE(writeWhole(t.path / "dangling", "created"));
    CHECK(fs::is_symlink(t.path / "dangling"));
    CHECK(readText(t.path / "sub" / "new.bin") == "created");

    // A loop of links is an error naming the file.
    fs::create_symlink("loop-b", t.path / "loop-a");
    fs::create_symlink("loop-a", t.path / "loop-b");
    OutputFile out;
    CHECK_FALSE(out.open((t.path / "loop-a").c_str()));
    CHECK(std::string(out.error()).find("loop-a") != std::string::npos);
}

TEST_CASE("output file: a FIFO is written through and stays a FIFO", "[output]")
{
    TempDir t;
    const fs::path fifo = t.path / "pipe";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    aam::test::FifoReader reader(fifo.string());
    const bool written = writeWhole(fifo, "through the pipe");
    const auto& received = reader.finish();
    CHECK(written);
    CHECK(std::string(received.begin(), received.end()) == "through the pipe");
    CHECK(fs::is_fifo(fifo));
    CHECK(entries(t.path) == 1);  // no temporary was made beside it
}

TEST_CASE("output file: a link to a FIFO, and /proc/self/fd/N of a pipe, are written through", "[output]")
{
    TempDir t;
    const fs::path fifo = t.path / "pipe", link = t.path / "link";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    fs::create_symlink("pipe", link);
    aam::test::FifoReader reader(fifo.string());
    CHECK(writeWhole(link, "via the link"));
    const auto& received = reader.finish();
    CHECK(std::string(received.begin(), received.end()) == "via the link");
    CHECK(fs::is_symlink(link));
    CHECK(fs::is_fifo(fifo));

    // What /dev/stdout is when stdout is a pipe: a link whose text ("pipe:[N]") is no path.
    int ends[2];
    REQUIRE(::pipe(ends) == 0);
    const std::string self = "/proc/self/fd/" + std::to_string(ends[1]);
    CHECK(writeWhole(self, "via proc"));
    ::close(ends[1]);
    char got[32] = {};
    CHECK(::read(ends[0], got, sizeof got) == 8);
    CHECK(std::string(got) == "via proc");
    ::close(ends[0]);
}

TEST_CASE("output file: a character device is written through, not replaced", "[output]")
{
    TempDir t;
    // Private device nodes in the test's own folder (root only): 1,3 is the null device, 1,7
    // the full one, which fails every write with ENOSPC.
    const fs::path null = t.path / "null", full = t.path / "full";
    if (::mknod(null.c_str(), S_IFCHR | 0600, makedev(1, 3)) != 0 ||
        ::mknod(full.c_str(), S_IFCHR | 0600, makedev(1, 7)) != 0) {
        WARN("cannot make device nodes here (not root?): " << std::strerror(errno));
        return;
    }
    OutputFile out;
    REQUIRE(out.open(null.c_str()));
    CHECK(out.mode() == WriteMode::Through);
    REQUIRE(out.write("discarded", 9));
    REQUIRE(out.commit());
    CHECK(fs::is_character_file(null));
    CHECK(entries(t.path) == 2);

    REQUIRE(out.open(full.c_str()));
    CHECK_FALSE(out.write("x", 1));
    CHECK(std::string(out.error()).find("No space left on device") != std::string::npos);
    CHECK(std::string(out.error()).find(full.string()) != std::string::npos);
    out.abandon();
    CHECK(fs::is_character_file(full));
    CHECK_FALSE(out.truncate(0));  // nothing can be taken back from a device
}

TEST_CASE("output file: a folder is refused and a missing folder named", "[output]")
{
    TempDir t;
    OutputFile out;
    CHECK_FALSE(out.open(t.path.c_str()));
    CHECK(std::string(out.error()).find("is a folder") != std::string::npos);
    const fs::path missing = t.path / "no-such-folder" / "x.bin";
    CHECK_FALSE(out.open(missing.c_str()));
    CHECK(std::string(out.error()) ==
          missing.string() + ": the folder " + (t.path / "no-such-folder").string() + " does not exist");
    // A file where a folder should be is named too, not its temporary.
    { std::ofstream(t.path / "a-file") << "x"; }
    const fs::path under_file = t.path / "a-file" / "x.bin";
    CHECK_FALSE(out.open(under_file.c_str()));
    CHECK(std::string(out.error()) == under_file.string() + ": " + (t.path / "a-file").string() + " is not a folder");
}

TEST_CASE("output file: truncate keeps only what was complete", "[output]")
{
    TempDir t;
    const fs::path file = t.path / "cut.bin";
    OutputFile out;
    REQUIRE(out.open(file.c_str()));
    REQUIRE(out.write("complete|partial", 16));
    REQUIRE(out.truncate(8));
    REQUIRE(out.write("!", 1));
    REQUIRE(out.commit());
    CHECK(readText(file) == "complete!");
}

TEST_CASE("output file: a file replaced by another writer while opening is still replaced, a deleted file's link refused",
          "[output]")
{
    TempDir t;
    const fs::path target = t.path / "shared.pts";
    writeText(target, "first\n");
    // Another writer renames new versions over the name as fast as it can (the annotator's
    // concurrent saves): every open here must still find the file and replace it.
    std::atomic<bool> stop{false};
    std::thread renamer([&] {
        for (int i = 0; !stop; ++i) {
            const fs::path temp = t.path / (".other.tmp-" + std::to_string(i));
            writeText(temp, "other " + std::to_string(i) + "\n");
            fs::rename(temp, target);
        }
    });
    int opened = 0;
    for (int i = 0; i < 300; ++i) {
        OutputFile out;
        INFO(out.error());
        if (out.open(target.c_str()) && out.write("mine\n", 5) && out.commit())
            ++opened;
    }
    stop = true;
    renamer.join();
    CHECK(opened == 300);

    // /proc/self/fd/N of a regular file that was deleted: there is no name to rename onto.
    const fs::path gone = t.path / "gone.txt";
    writeText(gone, "x\n");
    const int fd = ::open(gone.c_str(), O_RDONLY);
    REQUIRE(fd >= 0);
    fs::remove(gone);
    OutputFile out;
    const std::string link = "/proc/self/fd/" + std::to_string(fd);
    CHECK_FALSE(out.open(link.c_str()));
    CHECK(std::string(out.error()).find("has no name to replace it by") != std::string::npos);
    ::close(fd);
}
