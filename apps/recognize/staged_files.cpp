#include "staged_files.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

namespace fs = std::filesystem;

namespace pcl_spinrec::app {

fs::path StagedFiles::temporaryPath(const std::string& name) const {
  // The extension stays last so that writers choosing a format by extension still work.
  // A name may have a subfolder ("instances/carton_1.ply"): the temporary goes beside it.
  const fs::path p(name);
  return folder_ / p.parent_path() /
         (p.stem().string() + ".part-" + std::to_string(getpid()) + p.extension().string());
}

bool StagedFiles::prepare(std::string* why) {
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec || !fs::is_directory(folder_)) {
    if (why)
      *why = "--out: cannot create the folder '" + folder_.string() +
             "': " + (ec ? ec.message() : std::string("a file of that name exists"));
    return false;
  }
  return true;
}

bool StagedFiles::add(const std::string& name, const std::string& content, std::string* why) {
  return addWith(
      name,
      [&content](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        out.close();
        return static_cast<bool>(out);
      },
      why);
}

bool StagedFiles::addWith(const std::string& name,
                          const std::function<bool(const std::string& temporary_path)>& write,
                          std::string* why) {
  const fs::path tmp = temporaryPath(name);
  names_.push_back(name);
  std::error_code ec;
  if (tmp.parent_path() != folder_) fs::create_directories(tmp.parent_path(), ec);
  const bool wrote = write(tmp.string());
  const auto size = fs::file_size(tmp, ec);
  if (!wrote || ec || size == 0) {
    if (why) *why = "--out: cannot write '" + tmp.string() + "' (disk full or no permission?)";
    return false;
  }
  return true;
}

bool StagedFiles::commit(std::string* why) {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    std::error_code ec;
    fs::rename(temporaryPath(names_[i]), folder_ / names_[i], ec);
    if (ec) {
      if (why)
        *why = "--out: cannot rename '" + temporaryPath(names_[i]).string() + "' to '" +
               (folder_ / names_[i]).string() + "': " + ec.message();
      names_.erase(names_.begin(), names_.begin() + static_cast<std::ptrdiff_t>(i));
      return false;
    }
  }
  names_.clear();
  return true;
}

void StagedFiles::discard() {
  for (const auto& name : names_) {
    std::error_code ec;
    fs::remove(temporaryPath(name), ec);
  }
  names_.clear();
}

}  // namespace pcl_spinrec::app
