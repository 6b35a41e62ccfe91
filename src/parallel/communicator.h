// Communicator: the only door to MPI (MPI code lives in src/parallel/*.cpp; no header includes mpi.h).
//
// Without mpirun the process is one rank and every operation is local, so `tetscan render` runs the same
// code path with and without MPI (and never calls MPI_Init: Open MPI's singleton start refuses to run
// as root). Under mpirun, MpiSession initialises MPI and the communicator wraps MPI_COMM_WORLD.
//
// Every transfer is split into messages of at most maxMessageBytes() (MPI counts are int: 2^31 - 1
// elements), so images and exchanges over 2 GiB work. Failures are agreed: see agreeOnFailure().
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

namespace tetscan {

// Initialises MPI for the lifetime of the object iff the process was started by mpirun (Open MPI
// sets OMPI_COMM_WORLD_SIZE, PMIx launchers PMIX_RANK); finalises it on destruction.
class MpiSession {
  public:
    MpiSession(int &argc, char **&argv);
    ~MpiSession();
    MpiSession(const MpiSession &) = delete;
    MpiSession &operator=(const MpiSession &) = delete;
    static bool launchedByMpirun();
    // Whether MPI is running (this process is one rank of an mpirun job).
    static bool active();
    // The world rank, 0 without MPI: only rank 0 prints errors and progress.
    static int worldRank();
};

// The largest message of a chunked transfer: 1 GiB keeps every MPI count (bytes) well inside int.
constexpr size_t kMaxMessageBytes = size_t(1) << 30;

class Communicator {
  public:
    // The world: all ranks of the mpirun job, or this process alone without MPI. Collective under MPI
    // (rank 0's TETSCAN_MPI_MAX_MESSAGE_BYTES, if set, is broadcast so every rank chunks alike).
    static Communicator world();

    int rank() const { return rank_; }
    int size() const { return size_; }
    size_t maxMessageBytes() const { return maxMessageBytes_; }

    // How many ranks of this communicator share this rank's node (MPI_COMM_TYPE_SHARED); 1 without MPI.
    // Collective.
    int ranksOnThisNode() const;

    // Ranks with the same colour form a new communicator, ordered by their rank here. Collective.
    Communicator split(int color) const;

    // In-place element-wise sum over all ranks (chunked). Collective.
    void allreduceSum(std::vector<double> &values) const;
    double allreduceMax(double value) const;
    double allreduceMin(double value) const;
    // Rank `root`'s bytes on every rank (size first, then the chunks). Collective.
    void broadcast(std::vector<char> &bytes, int root) const;

    // Sparse exchange: sends[k] goes to rank k (empty: nothing), returns what each rank sent here.
    // Counts are exchanged first; the receive buffers are allocated and the allocation is agreed
    // (agreeOnFailure) before any payload moves, so running out of memory on a message is a clean,
    // common failure. `bytesSent` gets the bytes that left this rank (not counting sends to itself).
    // Collective.
    std::vector<std::vector<char>> exchange(std::vector<std::vector<char>> sends, uint64_t &bytesSent) const;

    // Each rank's bytes at `root` (the others get an empty list); taken by value so the root keeps its
    // own without a copy. Collective.
    std::vector<std::vector<char>> gather(std::vector<char> bytes, int root) const;

    // Failure agreement (house style: "a failure on one rank becomes the same clean exit on every rank").
    // Every rank calls this at the same point with its local failure (or nullptr). If any rank failed,
    // every rank throws the same Error: the exit code and message of the lowest failing rank (a
    // std::bad_alloc becomes exit code 1, "out of memory while <doing>"). Collective.
    void agreeOnFailure(std::exception_ptr localFailure, const std::string &doing) const;

    // Runs `step` and agrees on its failure (see agreeOnFailure). Collective.
    template <class Step> void collectively(const std::string &doing, Step &&step) const {
        std::exception_ptr failure;
        try {
            step();
        } catch (...) {
            failure = std::current_exception();
        }
        agreeOnFailure(failure, doing);
    }

  private:
    struct Handle;
    std::shared_ptr<Handle> handle_; // null without MPI
    int rank_ = 0, size_ = 1;
    size_t maxMessageBytes_ = kMaxMessageBytes;
};

// The exit code and message of an exception, as main() would report it.
struct FailureReport {
    int exitCode = 1;
    std::string message;
};
FailureReport describeFailure(std::exception_ptr failure, const std::string &doing);

} // namespace tetscan
