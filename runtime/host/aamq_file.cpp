#include "aamq_file.h"

#include "aamrt/format.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>

namespace aamrt::host {

namespace {

// What the first bytes of a model file say before the whole file is read (a 3 GB file that is
// no model is refused at once): its .aamq magic and the length its header records. Empty when
// they fit, else the problem.
const char* headerProblem(std::FILE* f, std::uint64_t file_bytes)
{
    namespace fmt = aamrt::format;
    std::uint8_t head[fmt::header::kFileBytesOffset + 4] = {};
    const std::size_t got = std::fread(head, 1, sizeof head, f);
    if (got < sizeof fmt::kMagic || std::memcmp(head, fmt::kMagic, sizeof fmt::kMagic) != 0)
        return "not an .aamq model (no AAMQ magic at the start; aam export writes them)";
    if (got < sizeof head)
        return "truncated: shorter than the .aamq header";
    const std::uint8_t* p = head + fmt::header::kFileBytesOffset;
    const std::uint64_t recorded = p[0] | p[1] << 8 | p[2] << 16 | std::uint64_t(p[3]) << 24;
    if (recorded != file_bytes)
        return recorded > file_bytes ? "truncated: shorter than its header says"
                                     : "longer than its header says (extended or not one model)";
    return nullptr;
}

}  // namespace

AlignedBuffer allocateAligned(std::size_t bytes)
{
    return AlignedBuffer(static_cast<std::uint8_t*>(std::aligned_alloc(16, (bytes + 15) / 16 * 16 + 16)));
}


namespace {

// Reads the whole model file into a 16-byte-aligned buffer, after checking it is one. False
// after printing "PROGRAM: PATH: problem" on stderr.
bool readAamqFile(const char* program, const char* path, AlignedBuffer& data, std::size_t& size)
{
    errno = 0;
    std::FILE* f = std::fopen(path, "rb");
    struct stat st {};
    if (!f || fstat(fileno(f), &st) != 0) {
        std::fprintf(stderr, "%s: %s: cannot read the model: %s\n", program, path, std::strerror(errno));
        if (f)
            std::fclose(f);
        return false;
    }
    const char* problem = S_ISDIR(st.st_mode)   ? "is a folder, not a model file"
                          : !S_ISREG(st.st_mode) ? "is not a regular file (a model is read whole)"
                                                 : headerProblem(f, std::uint64_t(st.st_size));
    if (problem) {
        std::fprintf(stderr, "%s: %s: %s\n", program, path, problem);
        std::fclose(f);
        return false;
    }
    size = std::size_t(st.st_size);
    data = allocateAligned(size);
    const bool ok = data && std::fseek(f, 0, SEEK_SET) == 0 && std::fread(data.get(), 1, size, f) == size;
    std::fclose(f);
    if (!ok)
        std::fprintf(stderr, "%s: %s: read error\n", program, path);
    return ok;
}

// The model from out.bytes, and the renderer for Render. False after writing the problem.
bool loadLoadedBytes(HostedUse use, HostedModel& out, char* error, std::size_t errorSize)
{
    aamrt::Diagnostic why;
    if (const aamrt::Status st = out.model.load(out.bytes.get(), out.byte_count, &why); st != aamrt::Status::Ok) {
        std::snprintf(error, errorSize, "%s (%s)", why.message, aamrt::statusText(st));
        return false;
    }
    if (use == HostedUse::Decode)
        return true;
    out.arena_bytes = aamrt::arenaBytes(out.model);
    out.arena = allocateAligned(out.arena_bytes);
    if (!out.arena || out.renderer.init(out.model, out.arena.get(), out.arena_bytes) != aamrt::Status::Ok) {
        std::snprintf(error, errorSize, "cannot set up the renderer (%zu bytes of working memory)", out.arena_bytes);
        return false;
    }
    return true;
}

}  // namespace

bool loadAamqFile(const char* program, const char* path, HostedUse use, HostedModel& out)
{
    if (!readAamqFile(program, path, out.bytes, out.byte_count))
        return false;
    char error[320];
    if (!loadLoadedBytes(use, out, error, sizeof error)) {
        std::fprintf(stderr, "%s: %s: %s\n", program, path, error);
        return false;
    }
    return true;
}

bool loadAamqBytes(const std::uint8_t* data, std::size_t size, HostedUse use, HostedModel& out, char* error,
                   std::size_t errorSize)
{
    out.bytes = allocateAligned(size);
    if (!out.bytes) {
        std::snprintf(error, errorSize, "out of memory for a model of %zu bytes", size);
        return false;
    }
    std::memcpy(out.bytes.get(), data, size);
    out.byte_count = size;
    return loadLoadedBytes(use, out, error, errorSize);
}

}  // namespace aamrt::host
