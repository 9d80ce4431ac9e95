/* The reference C loop of benchmarks/bench_reference.py: the same episodes as
 * prlib's engine (prlib/kernels.py, learn_runs with the egreedy rule), written
 * plainly in C so the engine's speed can be compared with compiled code.
 *
 * Workload (Sec. 6 of Fernandez & Veloso 2013, as prlib reads it):
 *   - the map is read from a file of '-' (wall), 'r', 'c', 'd' (free) rows;
 *     a state is y * width + x;
 *   - an episode starts in a uniform free cell other than the goal, at a
 *     uniform position inside it;
 *   - a move is the unit move of the action plus U(-0.2, 0.2) noise on each
 *     coordinate; a move whose straight path ends in or passes through a wall
 *     cell, or leaves the map, keeps the position;
 *   - Q-learning, alpha, gamma; the goal is terminal (its target is the
 *     reward 1 alone); reaching it on the h-th action gains gamma^(h-1);
 *   - epsilon-greedy with the paper's convention: in episode k the greedy
 *     action is taken with probability min(eps0 + k deps, 1), else a uniform
 *     action; greedy ties are broken uniformly at random;
 *   - SplitMix64, one stream per run, seeded by the run's 64-bit seed, drawn
 *     in the same order as the engine.
 *
 * Usage: reference MAP GOAL K H ALPHA GAMMA EPS0 DEPS SEED...
 * Prints one line per run "run W mean_steps steps" (W = mean gain over the K
 * episodes) and a last line "elapsed SECONDS steps TOTAL" timing the learning
 * loops only (not reading the map nor starting the process).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define A 4
static const double DX[A] = {0.0, 1.0, 0.0, -1.0}; /* N, E, S, W */
static const double DY[A] = {-1.0, 0.0, 1.0, 0.0};
static const double NOISE = 0.2;

static inline uint64_t next(uint64_t *s) { /* SplitMix64 */
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static inline double uniform(uint64_t *s) { return (double)(next(s) >> 11) * (1.0 / 9007199254740992.0); }
static inline int randint(uint64_t *s, int n) { return (int)(uniform(s) * n); }

static inline int greedy(const double *q, uint64_t *rng) {
    double best = q[0];
    int n_best = 1;
    for (int a = 1; a < A; a++) {
        if (q[a] > best) { best = q[a]; n_best = 1; }
        else if (q[a] == best) n_best++;
    }
    int pick = n_best == 1 ? 0 : randint(rng, n_best);
    for (int a = 0; a < A; a++)
        if (q[a] == best && pick-- == 0) return a;
    return 0;
}

typedef struct { int w, h; unsigned char *wall; int *free_cells; int n_free; } Map;

static int read_map(const char *path, Map *m) {
    FILE *f = fopen(path, "r");
    if (!f) { perror(path); return 1; }
    char line[4096];
    int cap = 64 * 64, n = 0;
    m->wall = malloc(cap);
    m->w = m->h = 0;
    while (fgets(line, sizeof line, f)) {
        size_t len = strcspn(line, "\r\n");
        if (len == 0 || line[0] == '#') continue;
        if (m->w == 0) m->w = (int)len;
        if ((int)len != m->w) { fprintf(stderr, "map: row %d is not %d wide\n", m->h, m->w); return 1; }
        if (n + m->w > cap) { cap = 2 * (n + m->w); m->wall = realloc(m->wall, cap); }
        for (int x = 0; x < m->w; x++) m->wall[n++] = line[x] == '-';
        m->h++;
    }
    fclose(f);
    m->free_cells = malloc(sizeof(int) * n);
    m->n_free = 0;
    for (int s = 0; s < n; s++) /* row-major, as domain.free_states */
        if (!m->wall[s]) m->free_cells[m->n_free++] = s;
    return m->n_free < 2;
}

/* c + u kept inside [c, c + 1): c + u rounds up to c + 1 when u is within half an ulp of 1. */
static inline double in_cell(int c, double u) {
    double x = c + u;
    return x >= c + 1.0 ? nextafter(c + 1.0, -INFINITY) : x;
}

/* Clip [*t0, *t1] of p + t d to lo <= p + t d < lo + 1 (slab test). */
static inline void slab(double p, double d, int lo, double *t0, double *t1) {
    if (d == 0.0) { if (p < lo || p >= lo + 1.0) { *t0 = 1.0; *t1 = 0.0; } return; }
    double a = (lo - p) / d, b = (lo + 1.0 - p) / d;
    if (a > b) { double t = a; a = b; b = t; }
    if (a > *t0) *t0 = a;
    if (b < *t1) *t1 = b;
}

/* Whether the move (x, y) -> (nx, ny) ends off the map or in a wall, or its
 * straight path crosses a wall cell (only possible beyond the 4-neighbours). */
static inline int blocked(const Map *m, double x, double y, double nx, double ny) {
    if (nx < 0.0 || ny < 0.0) return 1;
    int cx = (int)nx, cy = (int)ny, sx = (int)x, sy = (int)y;
    if (cy >= m->h || cx >= m->w || m->wall[cy * m->w + cx]) return 1;
    if (abs(cx - sx) + abs(cy - sy) <= 1) return 0;
    for (int gy = sy < cy ? sy : cy; gy <= (sy > cy ? sy : cy); gy++)
        for (int gx = sx < cx ? sx : cx; gx <= (sx > cx ? sx : cx); gx++)
            if (m->wall[gy * m->w + gx]) {
                double t0 = 0.0, t1 = 1.0;
                slab(x, nx - x, gx, &t0, &t1);
                slab(y, ny - y, gy, &t0, &t1);
                if (t0 < t1) return 1;
            }
    return 0;
}

/* One Q-learning episode; returns its gain, writes its length to *steps. */
static double episode(const Map *m, int goal, double *Q, double eps, int H,
                      double alpha, double gamma, uint64_t *rng, int *steps) {
    int s;
    do s = m->free_cells[randint(rng, m->n_free)]; while (s == goal);
    double x = in_cell(s % m->w, uniform(rng));
    double y = in_cell(s / m->w, uniform(rng));
    for (int h = 0; h < H; h++) {
        double *q = Q + (size_t)s * A;
        int a = uniform(rng) < eps ? greedy(q, rng) : randint(rng, A);
        double nx = x + DX[a] + (2.0 * uniform(rng) - 1.0) * NOISE;
        double ny = y + DY[a] + (2.0 * uniform(rng) - 1.0) * NOISE;
        if (!blocked(m, x, y, nx, ny)) { x = nx; y = ny; }
        int s2 = (int)y * m->w + (int)x;
        if (s2 == goal) {
            q[a] = (1.0 - alpha) * q[a] + alpha * 1.0;
            *steps = h + 1;
            return pow(gamma, h);
        }
        const double *q2 = Q + (size_t)s2 * A;
        double best = q2[0];
        for (int b = 1; b < A; b++) best = q2[b] > best ? q2[b] : best;
        q[a] = (1.0 - alpha) * q[a] + alpha * gamma * best;
        s = s2;
    }
    *steps = H;
    return 0.0;
}

int main(int argc, char **argv) {
    if (argc < 10) {
        fprintf(stderr, "usage: %s MAP GOAL K H ALPHA GAMMA EPS0 DEPS SEED...\n", argv[0]);
        return 2;
    }
    Map m;
    if (read_map(argv[1], &m)) { fprintf(stderr, "map: needs at least 2 free cells\n"); return 2; }
    int goal = atoi(argv[2]), K = atoi(argv[3]), H = atoi(argv[4]);
    double alpha = atof(argv[5]), gamma = atof(argv[6]), eps0 = atof(argv[7]), deps = atof(argv[8]);
    int runs = argc - 9;
    size_t S = (size_t)m.w * m.h;
    double *Q = malloc(sizeof(double) * S * A);
    double *W = malloc(sizeof(double) * runs);
    long long *run_steps = malloc(sizeof(long long) * runs), total = 0;

    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int r = 0; r < runs; r++) {
        uint64_t rng = strtoull(argv[9 + r], NULL, 10);
        memset(Q, 0, sizeof(double) * S * A);
        double gains = 0.0;
        long long n = 0;
        for (int k = 0; k < K; k++) {
            double eps = eps0 + k * deps;
            if (eps > 1.0) eps = 1.0;
            int steps;
            gains += episode(&m, goal, Q, eps, H, alpha, gamma, &rng, &steps);
            n += steps;
        }
        W[r] = gains / K;
        run_steps[r] = n;
        total += n;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    for (int r = 0; r < runs; r++)
        printf("run %.17g %.17g %lld\n", W[r], (double)run_steps[r] / K, run_steps[r]);
    printf("elapsed %.9f steps %lld\n", (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec), total);
    return 0;
}
