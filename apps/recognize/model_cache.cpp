#include "model_cache.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>

#include "staged_files.h"

namespace fs = std::filesystem;

namespace pcl_spinrec::app {
namespace {

/// The model file as a cache records it: absolute path, size and FNV-1a hash of its bytes.
bool modelSource(const std::string& path, std::string* source, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot read the model '" + path + "'";
    return false;
  }
  std::uint64_t h = 1469598103934665603ull, size = 0;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;
    }
    size += static_cast<std::uint64_t>(in.gcount());
  }
  char text[64];
  std::snprintf(text, sizeof text, " (%llu bytes, FNV-1a %016llx)",
                static_cast<unsigned long long>(size), static_cast<unsigned long long>(h));
  *source = fs::absolute(path).lexically_normal().string() + text;
  return true;
}

}  // namespace

std::size_t levelsWithImages(const PreparedModel& m) {
  std::size_t n = 0;
  for (const auto& l : m.levels) n += l.has_images;
  return n;
}

bool openModelCache(const std::string& dir, const std::string& model_path, ModelCache& cache,
                    std::string* why, const std::string& name, double scale) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) {
    *why = "cannot create the folder '" + dir + "'";
    return false;
  }
  if (!modelSource(model_path, &cache.source, why)) return false;
  if (scale != 1.0) {
    char text[64];
    std::snprintf(text, sizeof text, ", scaled by %.17g", scale);
    cache.source += text;
  }
  const std::string stem = name.empty() ? fs::path(model_path).stem().string() : name;
  cache.file = (fs::path(dir) / (stem + ".spinrec-model")).string();
  cache.enabled = true;
  return true;
}

bool loadModelCache(Recognizer& recognizer, ModelCache& cache, std::string* why) {
  cache.tried = true;
  if (!fs::exists(cache.file)) return true;
  const ResolvedParameters resolved = recognizer.resolve();
  if (!resolved.ok) return true;  // recognize() reports it
  const auto t0 = std::chrono::steady_clock::now();
  auto model = std::make_shared<PreparedModel>();
  const auto record = recognizer.modelRecord(resolved.d);
  if (!loadPreparedModel(cache.file, record, cache.source, *model, why)) return false;
  cache.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cache.loaded = true;
  cache.levels_with_images = levelsWithImages(*model);
  recognizer.setPreparedModel(std::move(model), record);
  return true;
}

bool saveModelCache(const Recognizer& recognizer, const ModelCache& cache, std::string* why) {
  const std::shared_ptr<PreparedModel> model = recognizer.preparedModel();
  if (!model || model->levels.empty() || levelsWithImages(*model) == 0) return true;
  if (cache.loaded && levelsWithImages(*model) == cache.levels_with_images) return true;
  return savePreparedModel(cache.file, *model, recognizer.modelRecord(model->d), cache.source, why);
}

bool prepareModelFile(const SurfaceInput& model, const RecognizerParams& params,
                      const ModelCache& cache, std::shared_ptr<PreparedModel>& prepared,
                      std::string* why) {
  Recognizer recognizer(params);
  recognizer.setModel(model);
  if (!recognizer.prepareModel(params.pipeline.sampling_interval, why)) return false;
  prepared = recognizer.preparedModel();
  const fs::path file(cache.file);
  StagedFiles files{file.parent_path()};
  return files.prepare(why) &&
         files.addWith(
             file.filename().string(),
             [&](const std::string& tmp) {
               return savePreparedModel(tmp, *prepared, recognizer.modelRecord(prepared->d),
                                        cache.source, why);
             },
             why) &&
         files.commit(why);
}

}  // namespace pcl_spinrec::app
