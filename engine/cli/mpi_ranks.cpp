#include "engine/cli/mpi_ranks.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef WINDFX_WITH_MPI
#include <mpi.h>
#endif

#include "core/errors.h"

namespace windfx::cli {

namespace {

const MpiRanks* gRanks = nullptr;

int environmentSize()
{
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
        if (const char* v = std::getenv(name)) return std::atoi(v);
    }
    return std::getenv("PMIX_RANK") ? 2 : 1;
}

}  // namespace

bool launchedAsRanks() { return environmentSize() > 1; }

MpiRanks::MpiRanks([[maybe_unused]] int& argc, [[maybe_unused]] char**& argv)
{
    if (!launchedAsRanks()) return;
#ifdef WINDFX_WITH_MPI
    MPI_Init(&argc, &argv);
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    mRank = static_cast<std::uint32_t>(rank), mSize = static_cast<std::uint32_t>(size), mActive = true;
#endif
}

MpiRanks::~MpiRanks()
{
#ifdef WINDFX_WITH_MPI
    if (mActive) MPI_Finalize();
#endif
}

bool MpiRanks::allSucceeded(bool ok) const
{
#ifdef WINDFX_WITH_MPI
    if (!mActive) return ok;
    int mine = ok ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return all == 1;
#else
    return ok;
#endif
}

void MpiRanks::abort(int exitCode) const
{
#ifdef WINDFX_WITH_MPI
    if (mActive) MPI_Abort(MPI_COMM_WORLD, exitCode);
#endif
    std::exit(exitCode);
}

const MpiRanks& mpiRanks()
{
    if (!gRanks) throw std::logic_error("mpiRanks() before main set them");
    return *gRanks;
}

void setMpiRanks(const MpiRanks* ranks) { gRanks = ranks; }

}  // namespace windfx::cli
