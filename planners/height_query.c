/* The course's height map queried in one call (planners/terrain.py, HeightMap.query): per point,
 * the ground's height (the highest block containing it, else 0), the distance to the outline of
 * the nearest block higher than that ground (inf without one), and the distance inside the outline
 * of the block it stands on (inf without one). Signed distances to each block's outline (< 0
 * inside) as the numpy path computes them, element for element (fabs, fmax, fmin, hypot: exact or
 * the same libm call), so every value is the same; boxes first, then discs (the order changes no
 * minimum or maximum). */
#include <math.h>

typedef struct {
    const double *box_c, *box_h; /* nb x 2: centres, half sizes */
    const double *disc_c, *disc_r; /* nd x 2, nd */
    const double *tops; /* nb + nd: boxes then discs */
    long nb, nd;
    double *sd; /* scratch, nb + nd */
} wbc_height_map;

void wbc_height_query(const wbc_height_map *h, const double *xy, long n, double *out) { /* out: 3 x n, ground, face, top */
    const long nblocks = h->nb + h->nd;
    double *ground = out, *face = out + n, *top = out + 2 * n;
    for (long p = 0; p < n; ++p) {
        const double x = xy[2 * p], y = xy[2 * p + 1];
        for (long b = 0; b < h->nb; ++b) {
            const double qx = fabs(x - h->box_c[2 * b]) - h->box_h[2 * b];
            const double qy = fabs(y - h->box_c[2 * b + 1]) - h->box_h[2 * b + 1];
            h->sd[b] = hypot(fmax(qx, 0.0), fmax(qy, 0.0)) + fmin(fmax(qx, qy), 0.0);
        }
        for (long b = 0; b < h->nd; ++b)
            h->sd[h->nb + b] = hypot(x - h->disc_c[2 * b], y - h->disc_c[2 * b + 1]) - h->disc_r[b];
        double g = 0.0;
        for (long b = 0; b < nblocks; ++b)
            if (h->sd[b] < 0.0 && h->tops[b] > g) g = h->tops[b];
        double f = INFINITY, t = INFINITY;
        for (long b = 0; b < nblocks; ++b) {
            const int higher = h->tops[b] > g + 1e-9;
            if (higher && h->sd[b] < f) f = h->sd[b];
            if (!higher && h->sd[b] < 0.0 && -h->sd[b] < t) t = -h->sd[b];
        }
        ground[p] = g;
        face[p] = f;
        top[p] = t;
    }
}
