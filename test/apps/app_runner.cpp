#include "app_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

extern char** environ;

namespace fs = std::filesystem;

namespace pcl_spinrec::test {

std::vector<std::string> AppRun::errLines() const {
  std::vector<std::string> lines;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  return lines;
}

pid_t spawnRecognizeApp(const std::vector<std::string>& args, const fs::path& scratch) {
  return spawnApp(PCL_SPINREC_RECOGNIZE_APP, args, scratch);
}

pid_t spawnApp(const std::string& app, const std::vector<std::string>& args,
               const fs::path& scratch) {
  const fs::path out_path = scratch / "app.stdout", err_path = scratch / "app.stderr";
  std::vector<std::string> storage{app};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, app.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

AppRun runRecognizeApp(const std::vector<std::string>& args, const fs::path& scratch) {
  return runApp(PCL_SPINREC_RECOGNIZE_APP, args, scratch);
}

AppRun runApp(const std::string& app, const std::vector<std::string>& args,
              const fs::path& scratch) {
  AppRun run;
  const pid_t pid = spawnApp(app, args, scratch);
  if (pid < 0) {
    run.err = "cannot start " + app;
    return run;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = readFile(scratch / "app.stdout");
  run.err = readFile(scratch / "app.stderr");
  return run;
}

fs::path freshTempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("pcl_spinrec_app_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeFile(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
}

std::vector<std::string> listFolder(const fs::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return names;
  for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename());
  return names;
}

}  // namespace pcl_spinrec::test
