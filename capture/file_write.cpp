#include "file_write.h"

#include "output_file.h"

namespace aam::capture {

Status writeFileAtomically(const std::string& path, const void* data, std::size_t size)
{
    aam::output::OutputFile file;
    if (!file.open(path.c_str()) || !file.write(data, size) || !file.commit())
        return Status::error(file.error(), file.errorNumber());
    return Status::ok();
}

}  // namespace aam::capture
