// Writing a whole text file (hrc/io/text_file.hpp).

#include "hrc/io/text_file.hpp"

#include "hrc/error.hpp"

#include <cerrno>
#include <fstream>
#include <string>
#include <system_error>

namespace hrc {

void write_text_file(const std::filesystem::path& path, std::string_view text, bool force) {
    std::error_code ec;
    if (!force && std::filesystem::exists(path, ec))
        throw InputError(path.string() + ": exists; add --force to replace it");
    errno = 0;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot open for writing (" + os_reason() + ")");
    out << text;
    if (!out.flush()) throw InputError(path.string() + ": write error (" + os_reason() + ")");
}

}  // namespace hrc
