#include "campaign_mpi.h"

#include <mpi.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "recognize/exit_codes.h"
#include "recognize/resources.h"

using nlohmann::json;

namespace pcl_spinrec::app {

namespace {

/// Messages between rank 0 and the workers; the payload is text (JSON or a task index).
enum Tag : int {
  kReady = 1,   ///< worker -> 0: {"pid", "host"}, once at the start
  kTask = 2,    ///< 0 -> worker: the task to run (CampaignTask::toJson() and its "index")
  kStop = 3,    ///< 0 -> worker: no more work
  kResult = 4,  ///< worker -> 0: TaskOutcome::toJson(); the worker is ready again
};

void sendText(int dest, int tag, const std::string& text) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

/// The next message from `source` (MPI_ANY_SOURCE: any rank), waiting by polling with short
/// sleeps: a blocking receive would spin on a core that a worker's threads need.
void receiveText(int source, int& from, int& tag, std::string& text) {
  for (;;) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (flag) {
      int count = 0;
      MPI_Get_count(&status, MPI_CHAR, &count);
      text.assign(static_cast<std::size_t>(count), '\0');
      MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      from = status.MPI_SOURCE;
      tag = status.MPI_TAG;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

/// Rank 0: models, journal, the tasks handed out; the campaign's exit code.
int schedule(Campaign& c, const MpiSession& mpi, std::string* why) {
  const auto t0 = std::chrono::steady_clock::now();
  const int workers = mpi.size() - 1;
  auto stopAll = [&] {
    for (int w = 1; w <= workers; ++w) sendText(w, kStop, "");
  };
  Journal journal;
  std::vector<TaskState> states;
  if (!journal.open(c, states, why)) {
    stopAll();
    return kExitUsage;
  }
  if (!prepareCampaignModels(c, why)) {  // the workers' kReady wait meanwhile
    stopAll();
    return interruptFlag() ? kExitInterrupted : kExitUsage;
  }
  CampaignScheduler scheduler(c, journal, std::move(states));
  std::map<int, std::pair<long, std::string>> who;  // rank -> pid, host
  std::vector<int> idle;
  int active = workers;
  bool journal_ok = true;
  while (active > 0) {
    while (!idle.empty() && journal_ok) {
      const std::optional<std::size_t> t = scheduler.next();
      if (!t) break;
      const int w = idle.back();
      idle.pop_back();
      journal_ok = scheduler.started(*t, w, who[w].first, who[w].second, why);
      json task = c.tasks[*t].toJson();
      task["index"] = *t;
      sendText(w, kTask, task.dump());
    }
    if (scheduler.running() == 0) {  // nothing is coming back: stop whoever waits for work
      for (int w : idle) sendText(w, kStop, "");
      active -= static_cast<int>(idle.size());
      idle.clear();
      if (active == 0) break;
    }
    int from = 0, tag = 0;
    std::string text;
    receiveText(MPI_ANY_SOURCE, from, tag, text);
    const json msg = json::parse(text, nullptr, false);
    if (tag == kReady) {
      who[from] = {msg.value("pid", -1L), msg.value("host", "")};
      idle.push_back(from);
    } else if (tag == kResult) {
      const TaskOutcome outcome = TaskOutcome::fromJson(msg);
      journal_ok = scheduler.finished(outcome, from, who[from].second, why) && journal_ok;
      scheduler.report(outcome, from);
      idle.push_back(from);
    }
  }
  if (!journal_ok) return kExitUsage;
  if (!writeCampaignJson(
          c, scheduler.states(), mpi.size(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), why))
    return kExitUsage;
  if (interruptFlag()) return kExitInterrupted;
  return campaignExitCode(c, scheduler.states());
}

/// A worker rank: asks for tasks and runs them until told to stop.
int work(Campaign& c) {
  sendText(0, kReady, json{{"pid", static_cast<long>(::getpid())}, {"host", hostName()}}.dump());
  for (;;) {
    int from = 0, tag = 0;
    std::string text;
    receiveText(0, from, tag, text);
    if (tag == kStop) return 0;
    if (tag != kTask) continue;
    const json task = json::parse(text);
    const TaskOutcome outcome = runCampaignTask(c, task.value("index", static_cast<std::size_t>(0)),
                                                CampaignTask::fromJson(task));
    sendText(0, kResult, outcome.toJson().dump());
  }
}

}  // namespace

bool launchedByMpi() {
  for (const char* v :
       {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

MpiSession::MpiSession(int* argc, char*** argv, bool enable) {
  if (!enable) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (active_) MPI_Finalize();
}

bool MpiSession::allOk(bool ok) const {
  if (!active_) return ok;
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all == 1;
}

int MpiSession::localWorkers() const {
  if (!active_) return 1;
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
  int mine = rank_ != 0 ? 1 : 0, count = 0;
  MPI_Allreduce(&mine, &count, 1, MPI_INT, MPI_SUM, local);
  MPI_Comm_free(&local);
  return count > 0 ? count : 1;
}

int runCampaignMpi(Campaign& c, const MpiSession& mpi, std::string* why) {
  return mpi.rank() == 0 ? schedule(c, mpi, why) : work(c);
}

}  // namespace pcl_spinrec::app
