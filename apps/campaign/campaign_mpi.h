#pragma once
/// \file campaign_mpi.h
/// pcl_spinrec_campaign over the ranks of an MPI job (built with PCL_SPINREC_WITH_MPI): rank 0
/// prepares the models once (DIR/models, read by every rank: DIR is on a file system all ranks
/// see), keeps the journal and hands the tasks out one at a time to the ranks that ask for work;
/// ranks 1..N-1 run them (runCampaignTask()) and report back. Rank 0 runs no task itself.

#include <string>

#include "campaign.h"

namespace pcl_spinrec::app {

/// True when an MPI launcher started this process (mpirun / mpiexec of Open MPI, srun, a PMI
/// or PMIx launcher): then MPI is initialised, otherwise the campaign runs in this process.
bool launchedByMpi();

/// MPI_Init_thread (threads: the main thread calls MPI) / MPI_Finalize for main(); rank and size
/// of MPI_COMM_WORLD (0 and 1 when not initialised).
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv, bool enable);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// True on every rank when `ok` is true on every rank (a collective call; true when not
  /// active): the ranks stop together when one of them could not read its inputs.
  bool allOk(bool ok) const;
  /// Worker ranks (not rank 0) on this machine, at least 1: each one's share of the cores.
  int localWorkers() const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

/// The campaign over the ranks of `mpi` (size >= 2): the exit code on rank 0, 0 on the others.
int runCampaignMpi(Campaign& c, const MpiSession& mpi, std::string* why);

}  // namespace pcl_spinrec::app
