#include "partflow/dns/parallel.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#ifdef PARTFLOW_DNS_MPI
#include "partflow/dns/parallel_mpi.hpp"
#endif

namespace partflow::dns {

Communicator::Communicator() = default;

bool mpi_built() {
#ifdef PARTFLOW_DNS_MPI
  return true;
#else
  return false;
#endif
}

#ifdef PARTFLOW_DNS_MPI

namespace {
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}
bool mpi_running() {
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  return init && !fin;
}
}  // namespace

Communicator Communicator::world() {
  Communicator c;
  if (!mpi_running()) return c;
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  if (c.size_ > 1) {
    auto impl = std::make_shared<Impl>();
    impl->comm = MPI_COMM_WORLD;
    c.impl_ = impl;
  }
  return c;
}

void Communicator::sum(double* x, std::size_t count) const {
  if (!parallel() || count == 0) return;
  std::vector<double> all(count * static_cast<std::size_t>(size_));
  MPI_Allgather(x, static_cast<int>(count), MPI_DOUBLE, all.data(), static_cast<int>(count), MPI_DOUBLE, impl_->comm);
  for (std::size_t q = 0; q < count; ++q) {
    double s = all[q];
    for (int r = 1; r < size_; ++r) s += all[static_cast<std::size_t>(r) * count + q];
    x[q] = s;
  }
}

double Communicator::max(double x) const {
  if (!parallel()) return x;
  double m = x;
  MPI_Allreduce(&x, &m, 1, MPI_DOUBLE, MPI_MAX, impl_->comm);
  return m;
}

void Communicator::broadcast(void* data, std::size_t bytes, int root) const {
  if (!parallel() || bytes == 0) return;
  MPI_Bcast(data, static_cast<int>(bytes), MPI_BYTE, root, impl_->comm);
}

std::vector<long> Communicator::all_gather(long value) const {
  std::vector<long> all(static_cast<std::size_t>(size_), value);
  if (parallel()) MPI_Allgather(&value, 1, MPI_LONG, all.data(), 1, MPI_LONG, impl_->comm);
  return all;
}

void Communicator::gather(const void* local, std::size_t bytes, std::vector<unsigned char>& all) const {
  if (!parallel()) {
    all.assign(static_cast<const unsigned char*>(local), static_cast<const unsigned char*>(local) + bytes);
    return;
  }
  const std::vector<long> sizes = all_gather(static_cast<long>(bytes));
  std::vector<int> counts(sizes.begin(), sizes.end()), offsets(sizes.size(), 0);
  for (std::size_t r = 1; r < sizes.size(); ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  if (root()) all.assign(static_cast<std::size_t>(offsets.back() + counts.back()), 0);
  MPI_Gatherv(local, static_cast<int>(bytes), MPI_BYTE, root() ? all.data() : nullptr, counts.data(), offsets.data(),
              MPI_BYTE, 0, impl_->comm);
}

void Communicator::exchange(const Grid& g, Field& f) const {
  if (!parallel() || !g.distributed()) return;
  const std::size_t plane = g.plane_size();
  const int G = g.ghost, own = g.owned_planes();
  const int count = static_cast<int>(plane * static_cast<std::size_t>(G));
  const int below = (rank_ + size_ - 1) % size_, above = (rank_ + 1) % size_;
  double* d = f.data();
  // My lowest G planes are the upper ghosts of the rank below; my upper ghosts come from the rank above.
  MPI_Sendrecv(d + plane * G, count, MPI_DOUBLE, below, 31, d + plane * (G + own), count, MPI_DOUBLE, above, 31,
               impl_->comm, MPI_STATUS_IGNORE);
  // My highest G planes are the lower ghosts of the rank above; my lower ghosts come from the rank below.
  MPI_Sendrecv(d + plane * own, count, MPI_DOUBLE, above, 32, d, count, MPI_DOUBLE, below, 32, impl_->comm,
               MPI_STATUS_IGNORE);
}

void Communicator::abort(int code) const {
  if (mpi_running()) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

MpiSession::MpiSession() {
  if (!launched_by_mpi()) return;
  int init = 0;
  MPI_Initialized(&init);
  if (init) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  initialised_ = true;
}

MpiSession::~MpiSession() {
  if (initialised_ && mpi_running()) MPI_Finalize();
}

#else  // no MPI: one rank

Communicator Communicator::world() { return Communicator(); }
void Communicator::sum(double*, std::size_t) const {}
double Communicator::max(double x) const { return x; }
void Communicator::broadcast(void*, std::size_t, int) const {}
std::vector<long> Communicator::all_gather(long value) const { return {value}; }
void Communicator::gather(const void* local, std::size_t bytes, std::vector<unsigned char>& all) const {
  all.assign(static_cast<const unsigned char*>(local), static_cast<const unsigned char*>(local) + bytes);
}
void Communicator::exchange(const Grid&, Field&) const {}
void Communicator::abort(int code) const { std::exit(code); }
MpiSession::MpiSession() = default;
MpiSession::~MpiSession() = default;

#endif

void Communicator::exchange(const Grid& g, Velocity& u) const {
  for (auto& c : u.c) exchange(g, c);
}

Field Communicator::gather_field(const Grid& g, const Field& f) const {
  const std::size_t bytes = (g.owned_end() - g.owned_begin()) * sizeof(double);
  std::vector<unsigned char> all;
  gather(f.data() + g.owned_begin(), bytes, all);
  Field out(all.size() / sizeof(double));
  if (!all.empty()) std::memcpy(out.data(), all.data(), all.size());
  return out;
}

void Communicator::scatter_field(const Grid& g, const Field& whole, Field& f) const {
  const std::size_t plane = g.plane_size();
  std::copy(whole.begin() + static_cast<std::ptrdiff_t>(plane * g.k_begin()),
            whole.begin() + static_cast<std::ptrdiff_t>(plane * g.k_end()),
            f.begin() + static_cast<std::ptrdiff_t>(g.owned_begin()));
  exchange(g, f);
}

}  // namespace partflow::dns
