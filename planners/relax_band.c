/* The elastic band's gradient descent (planners/object_path.py, _relax_band) in one call: the
 * numpy path's element-wise operations in its order, one operation at a time, so every iterate is
 * the same to the bit (about 100x faster: 20,000 iterations of a few dozen points each are
 * numpy's per-operation overhead, not arithmetic). Contracting a product and a sum into one fused
 * multiply-add would round once instead of twice: it is turned off for this file. */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* numpy's minimum and maximum of two numbers that are not NaN (the band's are not) */
static double lesser(double a, double b) { return a < b ? a : (b < a ? b : a); }
static double greater(double a, double b) { return a > b ? a : (b > a ? b : a); }

/* zmax: the allowed height at each of the n points (inf where nothing is above); z: the band, out.
 * Returns 0, or -1 when the work arrays cannot be allocated. */
int wbc_relax_band(const double *zmax, long n, double z_nom, long iters, double rho0, double eta,
                   double k_att, double k_smooth, double *z) {
    double *lap = calloc((size_t)(n > 0 ? n : 1), sizeof(double));
    double *znew = malloc((size_t)(n > 0 ? n : 1) * sizeof(double));
    if (!lap || !znew) {
        free(lap);
        free(znew);
        return -1;
    }
    const double inv_rho0 = 1.0 / rho0, step = 0.4 / (k_att + 4.0 * k_smooth);
    for (long i = 0; i < n; ++i)
        z[i] = lesser(z_nom, isfinite(zmax[i]) ? zmax[i] - 0.5 * rho0 : z_nom);
    for (long it = 0; it < iters; ++it) {
        for (long i = 1; i + 1 < n; ++i)
            lap[i] = 2.0 * z[i] - z[i - 1] - z[i + 1];
        for (long i = 0; i < n; ++i) {
            const double rho = isfinite(zmax[i]) ? zmax[i] - z[i] : INFINITY;
            const int near = rho < rho0;
            double grad = k_att * (z[i] - z_nom);
            const double r = near ? greater(rho, 1e-4) : 1.0;
            const double barrier = eta * (1.0 / r - inv_rho0) / (r * r);
            grad = grad + (near ? barrier : 0.0);
            grad = grad + k_smooth * lap[i];
            const double move = lesser(greater(step * grad, -1e-3), 1e-3);
            znew[i] = z[i] - move;
        }
        if (n > 0)
            znew[0] = znew[n - 1] = z_nom;
        for (long i = 0; i < n; ++i)
            z[i] = lesser(znew[i], isfinite(zmax[i]) ? zmax[i] - 5e-3 : INFINITY);
    }
    free(lap);
    free(znew);
    return 0;
}
