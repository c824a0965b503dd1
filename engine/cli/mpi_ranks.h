#pragma once
// MPI ranks as the shards of a run (docs/SCALING.md): `mpirun -np N windfx run PRESET` runs shard R
// of N on rank R. MPI is initialised only when a launcher started the process (mpirun sets
// OMPI_COMM_WORLD_SIZE, PMIx launchers PMIX_RANK, others PMI_SIZE), so a plain `windfx run` never
// touches it, and a build without MPI (CMake WINDFX_MPI=OFF, or none found) refuses to run as
// ranks rather than run N whole runs over each other.
#include <cstdint>

namespace windfx::cli {

class MpiRanks {
public:
    /// Initialises MPI when launched as ranks; a lone process is rank 0 of 1.
    MpiRanks(int& argc, char**& argv);
    ~MpiRanks();
    MpiRanks(const MpiRanks&) = delete;
    MpiRanks& operator=(const MpiRanks&) = delete;

    std::uint32_t rank() const { return mRank; }
    std::uint32_t size() const { return mSize; }
    bool active() const { return mActive; }

    /// Waits for every rank; false when some rank failed (its `ok` false).
    bool allSucceeded(bool ok) const;
    /// Ends every rank of the job (a rank that failed before the others got to a collective).
    [[noreturn]] void abort(int exitCode) const;

private:
    std::uint32_t mRank = 0, mSize = 1;
    bool mActive = false;
};

/// The ranks of this process (set by main); rank 0 of 1 outside mpirun.
const MpiRanks& mpiRanks();
void setMpiRanks(const MpiRanks* ranks);

/// Whether a launcher started this process as one of several ranks (whatever the build).
bool launchedAsRanks();

}  // namespace windfx::cli
