#include "parallel/communicator.h"

#include "core/error.h"

#include <mpi.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>
#include <time.h>

namespace tetscan {

namespace {

bool gInitialised = false;

// One tag per kind of transfer; messages between two ranks with the same tag arrive in posting order
// (MPI's non-overtaking rule), which is what lets the chunks of one payload share a tag.
constexpr int kExchangeTag = 1;
constexpr int kGatherTag = 2;

std::string envOrEmpty(const char *name) {
    const char *v = std::getenv(name);
    return v ? std::string(v) : std::string();
}

// Posts the receives (or sends) of one payload as chunks of at most `chunk` bytes.
void postChunks(char *data, uint64_t bytes, size_t chunk, int peer, int tag, MPI_Comm comm, bool receive,
                std::vector<MPI_Request> &requests) {
    for (uint64_t at = 0; at < bytes; at += chunk) {
        const int n = int(std::min<uint64_t>(chunk, bytes - at));
        MPI_Request r;
        if (receive)
            MPI_Irecv(data + at, n, MPI_BYTE, peer, tag, comm, &r);
        else
            MPI_Isend(data + at, n, MPI_BYTE, peer, tag, comm, &r);
        requests.push_back(r);
    }
}

} // namespace

struct Communicator::Handle {
    MPI_Comm comm = MPI_COMM_NULL;
    bool owned = false;
    ~Handle() {
        if (owned && comm != MPI_COMM_NULL && gInitialised) MPI_Comm_free(&comm);
    }
};

MpiSession::MpiSession(int &argc, char **&argv) {
    if (launchedByMpirun() && !gInitialised) {
        MPI_Init(&argc, &argv);
        gInitialised = true;
    }
}

MpiSession::~MpiSession() {
    if (gInitialised) {
        MPI_Finalize();
        gInitialised = false;
    }
}

bool MpiSession::launchedByMpirun() {
    return !envOrEmpty("OMPI_COMM_WORLD_SIZE").empty() || !envOrEmpty("PMIX_RANK").empty();
}

bool MpiSession::active() { return gInitialised; }

int MpiSession::worldRank() {
    if (!gInitialised) return 0;
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

Communicator Communicator::world() {
    Communicator c;
    if (!gInitialised) return c;
    c.handle_ = std::make_shared<Handle>();
    c.handle_->comm = MPI_COMM_WORLD;
    MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
    // A smaller message limit (for tests of the chunking) must be the same on every rank.
    unsigned long long limit = kMaxMessageBytes;
    if (c.rank_ == 0) {
        const std::string v = envOrEmpty("TETSCAN_MPI_MAX_MESSAGE_BYTES");
        char *end = nullptr;
        const unsigned long long parsed = v.empty() ? 0 : std::strtoull(v.c_str(), &end, 10);
        if (parsed > 0 && end && *end == '\0') limit = std::min<unsigned long long>(parsed, kMaxMessageBytes);
    }
    MPI_Bcast(&limit, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    c.maxMessageBytes_ = size_t(limit);
    return c;
}

int Communicator::ranksOnThisNode() const {
    if (!handle_ || size_ == 1) return 1;
    MPI_Comm node;
    MPI_Comm_split_type(handle_->comm, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
    int n = 1;
    MPI_Comm_size(node, &n);
    MPI_Comm_free(&node);
    return n;
}

Communicator Communicator::split(int color) const {
    Communicator c;
    c.maxMessageBytes_ = maxMessageBytes_;
    if (!handle_) return c;
    c.handle_ = std::make_shared<Handle>();
    c.handle_->owned = true;
    MPI_Comm_split(handle_->comm, color, rank_, &c.handle_->comm);
    MPI_Comm_rank(c.handle_->comm, &c.rank_);
    MPI_Comm_size(c.handle_->comm, &c.size_);
    return c;
}

void Communicator::allreduceSum(std::vector<double> &values) const {
    if (!handle_ || size_ == 1) return;
    const size_t chunk = std::max<size_t>(1, maxMessageBytes_ / sizeof(double));
    for (size_t at = 0; at < values.size(); at += chunk) {
        const int n = int(std::min(chunk, values.size() - at));
        MPI_Allreduce(MPI_IN_PLACE, values.data() + at, n, MPI_DOUBLE, MPI_SUM, handle_->comm);
    }
}

double Communicator::allreduceMax(double value) const {
    if (!handle_ || size_ == 1) return value;
    double out = value;
    MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_MAX, handle_->comm);
    return out;
}

double Communicator::allreduceMin(double value) const {
    if (!handle_ || size_ == 1) return value;
    double out = value;
    MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_MIN, handle_->comm);
    return out;
}

void Communicator::broadcast(std::vector<char> &bytes, int root) const {
    if (!handle_ || size_ == 1) return;
    unsigned long long n = bytes.size();
    MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, handle_->comm);
    collectively("receiving a broadcast of " + std::to_string(n) + " bytes", [&] {
        if (rank_ != root) bytes.resize(size_t(n));
    });
    for (unsigned long long at = 0; at < n; at += maxMessageBytes_) {
        const int count = int(std::min<unsigned long long>(maxMessageBytes_, n - at));
        MPI_Bcast(bytes.data() + at, count, MPI_BYTE, root, handle_->comm);
    }
}

std::vector<std::vector<char>> Communicator::exchange(std::vector<std::vector<char>> sends, uint64_t &bytesSent) const {
    sends.resize(size_t(size_));
    std::vector<std::vector<char>> received(static_cast<size_t>(size_));
    bytesSent = 0;
    if (!handle_ || size_ == 1) {
        received[size_t(rank_)] = std::move(sends[size_t(rank_)]);
        return received;
    }
    std::vector<unsigned long long> sendCounts(static_cast<size_t>(size_)), recvCounts(static_cast<size_t>(size_));
    for (size_t k = 0; k < sends.size(); ++k)
        sendCounts[k] = sends[k].size();
    MPI_Alltoall(sendCounts.data(), 1, MPI_UNSIGNED_LONG_LONG, recvCounts.data(), 1, MPI_UNSIGNED_LONG_LONG,
                 handle_->comm);
    uint64_t incoming = 0;
    for (size_t k = 0; k < recvCounts.size(); ++k)
        if (int(k) != rank_) incoming += recvCounts[k];
    collectively("receiving " + std::to_string(incoming) + " bytes of triangles", [&] {
        for (size_t k = 0; k < recvCounts.size(); ++k)
            if (int(k) != rank_) received[k].resize(size_t(recvCounts[k]));
    });
    std::vector<MPI_Request> requests;
    for (int k = 0; k < size_; ++k)
        if (k != rank_)
            postChunks(received[size_t(k)].data(), recvCounts[size_t(k)], maxMessageBytes_, k, kExchangeTag,
                       handle_->comm, true, requests);
    for (int k = 0; k < size_; ++k)
        if (k != rank_) {
            postChunks(sends[size_t(k)].data(), sends[size_t(k)].size(), maxMessageBytes_, k, kExchangeTag,
                       handle_->comm, false, requests);
            bytesSent += sends[size_t(k)].size();
        }
    MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    received[size_t(rank_)] = std::move(sends[size_t(rank_)]);
    return received;
}

std::vector<std::vector<char>> Communicator::gather(std::vector<char> bytes, int root) const {
    std::vector<std::vector<char>> out;
    if (!handle_ || size_ == 1) {
        out.push_back(std::move(bytes));
        return out;
    }
    unsigned long long mine = bytes.size();
    std::vector<unsigned long long> counts(static_cast<size_t>(size_));
    MPI_Gather(&mine, 1, MPI_UNSIGNED_LONG_LONG, counts.data(), 1, MPI_UNSIGNED_LONG_LONG, root, handle_->comm);
    collectively("gathering results", [&] {
        if (rank_ != root) return;
        out.resize(size_t(size_));
        for (int k = 0; k < size_; ++k)
            if (k != root) out[size_t(k)].resize(size_t(counts[size_t(k)]));
    });
    std::vector<MPI_Request> requests;
    if (rank_ == root) {
        for (int k = 0; k < size_; ++k)
            if (k != root)
                postChunks(out[size_t(k)].data(), counts[size_t(k)], maxMessageBytes_, k, kGatherTag, handle_->comm,
                           true, requests);
        out[size_t(root)] = std::move(bytes);
    } else {
        postChunks(bytes.data(), bytes.size(), maxMessageBytes_, root, kGatherTag, handle_->comm, false, requests);
    }
    MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    return out;
}

FailureReport describeFailure(std::exception_ptr failure, const std::string &doing) {
    FailureReport r;
    try {
        std::rethrow_exception(failure);
    } catch (const Error &e) {
        r.exitCode = e.exitCode();
        r.message = e.what();
    } catch (const std::bad_alloc &) {
        r.exitCode = kExitInvalidInput;
        r.message = "out of memory while " + doing;
    } catch (const std::exception &e) {
        r.exitCode = kExitInvalidInput;
        r.message = e.what();
    } catch (...) {
        r.exitCode = kExitInvalidInput;
        r.message = "unknown failure while " + doing;
    }
    return r;
}

void Communicator::agreeOnFailure(std::exception_ptr localFailure, const std::string &doing) const {
    if (!handle_ || size_ == 1) {
        if (!localFailure) return;
        const FailureReport r = describeFailure(localFailure, doing);
        throw Error(r.exitCode, r.message);
    }
    int failing = localFailure ? rank_ : size_;
    int lowest = size_;
    // Wait politely: ranks that arrive early (all but rank 0 while it reads the mesh, fast ranks while
    // slow ones render) would otherwise spin inside MPI and, with more ranks than cores, take the CPU
    // from the ranks still working. Polling every 100 us adds at most that to a step.
    MPI_Request request;
    MPI_Iallreduce(&failing, &lowest, 1, MPI_INT, MPI_MIN, handle_->comm, &request);
    for (int done = 0;;) {
        MPI_Test(&request, &done, MPI_STATUS_IGNORE);
        if (done) break;
        const timespec pause{0, 100000};
        nanosleep(&pause, nullptr);
    }
    if (lowest == size_) return;
    // The lowest failing rank tells everyone its code and message (a small message: a fixed buffer, so
    // that agreeing on an out-of-memory failure does not itself allocate much).
    int code = kExitInvalidInput;
    char text[4096] = {};
    if (rank_ == lowest) {
        const FailureReport r = describeFailure(localFailure, doing);
        code = r.exitCode;
        std::strncpy(text, r.message.c_str(), sizeof(text) - 1);
    }
    MPI_Bcast(&code, 1, MPI_INT, lowest, handle_->comm);
    MPI_Bcast(text, int(sizeof(text)), MPI_CHAR, lowest, handle_->comm);
    throw Error(code, std::string(text));
}

} // namespace tetscan
