#include "sphheat/parallel.hpp"

#include <cstdlib>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sphheat {

int default_thread_count() {
    if (const char* env = std::getenv("OMP_NUM_THREADS")) {
        try {
            const int n = std::stoi(env);
            if (n > 0) return n;
        } catch (...) {
            // An unparsable OMP_NUM_THREADS falls back to the default, as OpenMP itself does.
        }
    }
    return 2;
}

int resolve_thread_count(int threads) { return threads > 0 ? threads : default_thread_count(); }

int thread_index() {
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

bool have_openmp() {
#ifdef _OPENMP
    return true;
#else
    return false;
#endif
}

}  // namespace sphheat
