#include "aamrt/format.h"
#include "aamrt/status.h"
#include "diagnostic.h"

#include <cstdarg>
#include <cstdio>

namespace aamrt {

Status report(Diagnostic* diagnostic, Status status, const char* format, ...)
{
    if (diagnostic) {
        std::va_list args;
        va_start(args, format);
        std::vsnprintf(diagnostic->message, sizeof diagnostic->message, format, args);
        va_end(args);
    }
    return status;
}

const char* statusText(Status status)
{
    switch (status) {
    case Status::Ok: return "ok";
    case Status::TooSmall: return "file too small for an .aamq header";
    case Status::BadMagic: return "not an .aamq model (bad magic)";
    case Status::UnsupportedVersion: return "unsupported .aamq format version";
    case Status::WrongEndianness: return "wrong endianness";
    case Status::BadHeader: return "corrupt header";
    case Status::SizeMismatch: return "file size does not match the header (truncated or extended)";
    case Status::BadDimension: return "dimension out of range";
    case Status::BadSectionTable: return "corrupt section table";
    case Status::SectionOutOfBounds: return "section outside the file or overlapping another";
    case Status::SectionMisaligned: return "section not 16-byte aligned";
    case Status::SectionSize: return "section size does not match the dimensions";
    case Status::SectionCrc: return "section CRC mismatch";
    case Status::BadContent: return "value out of range inside a section";
    case Status::BufferMisaligned: return "model buffer not 16-byte aligned";
    case Status::NotLoaded: return "model or renderer not ready";
    case Status::ArenaTooSmall: return "arena too small";
    case Status::BadFrame: return "bad frame (pixels, size, stride or format)";
    case Status::BadParams: return "bad parameters (null, or more values than modes)";
    case Status::BadPose: return "bad pose (not finite or out of range)";
    case Status::BadOption: return "option out of range";
    case Status::NoHead3d: return "the model has no 3D shape (export it from a model trained with --3d)";
    case Status::NoCByAngles:
        return "the model has not c's change with the head's angles (export it from a model trained with --3d)";
    }
    return "unknown status";
}

namespace format {

const char* sectionName(std::uint32_t id)
{
    switch (static_cast<SectionId>(id)) {
    case SectionId::ModeSd: return "MODE_SD";
    case SectionId::ShapeMean: return "SHAPE_MEAN";
    case SectionId::ShapeScale: return "SHAPE_SCALE";
    case SectionId::ShapeBasis: return "SHAPE_BASIS";
    case SectionId::TextureMean: return "TEXTURE_MEAN";
    case SectionId::TextureScale: return "TEXTURE_SCALE";
    case SectionId::TextureBasis: return "TEXTURE_BASIS";
    case SectionId::Triangles: return "TRIANGLES";
    case SectionId::RefShape: return "REF_SHAPE";
    case SectionId::CopyPixels: return "COPY_RUNS";
    case SectionId::BlendRuns: return "BLEND_RUNS";
    case SectionId::Expressions: return "EXPRESSIONS";
    case SectionId::BlendTriangles: return "BLEND_TRIANGLES";
    case SectionId::BlendEntries: return "BLEND_ENTRIES";
    case SectionId::Head3d: return "HEAD_3D";
    case SectionId::CByAngles: return "C_BY_ANGLES";
    }
    return "unknown";
}

}  // namespace format
}  // namespace aamrt
