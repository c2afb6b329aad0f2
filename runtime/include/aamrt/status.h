// Error codes of the runtime. Nothing in runtime/ throws; every function that can fail returns a
// Status, and the loader also fills a Diagnostic with a sentence naming the problem.
#pragma once

namespace aamrt {

enum class Status : int {
    Ok = 0,
    TooSmall,            // buffer shorter than a header
    BadMagic,            // not an .aamq file
    UnsupportedVersion,  // a format version this runtime does not know
    WrongEndianness,     // endianness tag wrong (or a big-endian host)
    BadHeader,           // header size, CRC or reserved bytes wrong
    SizeMismatch,        // file length in the header differs from the buffer
    BadDimension,        // a count or size in the header out of range
    BadSectionTable,     // table CRC, duplicate, unknown or missing section
    SectionOutOfBounds,  // a section outside the file or overlapping another
    SectionMisaligned,   // a section not on a 16-byte boundary
    SectionSize,         // a section's length does not match the header's dimensions
    SectionCrc,          // a section's CRC32 does not match its bytes
    BadContent,          // a value inside a section out of range (index, NaN, weight sum)
    BufferMisaligned,    // the caller's buffer is not 16-byte aligned
    NotLoaded,           // a model or renderer used before a successful load/init
    ArenaTooSmall,       // the working memory handed in is smaller than arenaBytes()
    BadFrame,            // null pixels, zero or huge size, stride too small, unknown format
    BadParams,           // more parameters than modes, null pointer
    BadPose,             // non-finite or absurd pose
    BadOption,           // an option value out of its range
    NoHead3d,            // a head pose asked of a model without the HEAD_3D section
    NoCByAngles,         // the expression put at a head pose by a model without C_BY_ANGLES
};

// A short fixed description of a status ("section CRC mismatch").
const char* statusText(Status status);

// Where the loader writes its detailed message; fixed size, no allocation.
struct Diagnostic {
    char message[192] = {};
};

}  // namespace aamrt
