/* Processing orders for the thesis model: voxels sorted by distance to the light.
 *
 * quick: randomized quicksort of voxel indices on the exact 64-bit key (the thesis's
 *        O(n log n) baseline, section 5.1).
 * radix: O(n) LSD radix sort on the top 32 bits of the key's range (section 7.1: "fix the
 *        length"), then runs of equal truncated keys are sorted on the exact key, so the
 *        result respects exactly the same "strictly smaller key" relation as quick.
 * slab:  the sort-free alternative (section 7.1, after Kniss): planes perpendicular to the
 *        light, one voxel thick, bucketed with a counting pass.
 */
#include "internal.h"

/* Order-preserving map from a signed key to an unsigned one. */
static inline uint64_t key_bits(int64_t key) {
    return (uint64_t)key ^ 0x8000000000000000ull;
}

static inline int64_t key_of_index(const cv_keys *t, uint32_t idx) {
    int32_t i, j, k;
    cv_decode(t, idx, &i, &j, &k);
    return cv_key(t, i, j, k);
}

/* Where the keys come from during a sort: stored (hi/lo halves of key_bits, indexed by
 * voxel) or recomputed from the per-axis tables. */
typedef struct {
    const uint32_t *hi, *lo;
    const cv_keys *t;
} key_source;

static inline uint64_t fetch(const key_source *s, uint32_t idx) {
    if (s->hi) return ((uint64_t)s->hi[idx] << 32) | s->lo[idx];
    return key_bits(key_of_index(s->t, idx));
}

static inline uint32_t xorshift32(uint32_t *state) {
    uint32_t x = *state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *state = x;
}

static void insertion_sort(uint32_t *a, uint32_t count, const key_source *s) {
    for (uint32_t m = 1; m < count; m++) {
        uint32_t v = a[m];
        uint64_t kv = fetch(s, v);
        uint32_t p = m;
        while (p > 0 && fetch(s, a[p - 1]) > kv) {
            a[p] = a[p - 1];
            p--;
        }
        a[p] = v;
    }
}

/* Randomized quicksort with a three-way partition (many voxels share a key exactly, e.g. a
 * whole plane under an axis-aligned sun). Recurses on the smaller side: O(log n) stack. */
static void quicksort(uint32_t *a, uint32_t count, const key_source *s, uint32_t *rng) {
    while (count > 16) {
        uint64_t pivot = fetch(s, a[xorshift32(rng) % count]);
        uint32_t lt = 0, m = 0, gt = count;
        while (m < gt) {
            uint64_t km = fetch(s, a[m]);
            if (km < pivot) {
                uint32_t tmp = a[lt]; a[lt] = a[m]; a[m] = tmp;
                lt++; m++;
            } else if (km > pivot) {
                gt--;
                uint32_t tmp = a[gt]; a[gt] = a[m]; a[m] = tmp;
            } else {
                m++;
            }
        }
        uint32_t left = lt, right = count - gt;
        if (left < right) {
            quicksort(a, left, s, rng);
            a += gt;
            count = right;
        } else {
            quicksort(a + gt, right, s, rng);
            count = left;
        }
    }
    insertion_sort(a, count, s);
}

void cv_order_quick(const cv_keys *t, uint32_t *order, uint32_t *key_hi, uint32_t *key_lo) {
    uint32_t idx = 0;
    for (int32_t k = 0; k < t->nz; k++)
        for (int32_t j = 0; j < t->ny; j++)
            for (int32_t i = 0; i < t->nx; i++, idx++) {
                uint64_t b = key_bits(cv_key(t, i, j, k));
                key_hi[idx] = (uint32_t)(b >> 32);
                key_lo[idx] = (uint32_t)b;
                order[idx] = idx;
            }
    key_source s = {key_hi, key_lo, t};
    uint32_t rng = 0x9E3779B9u; /* fixed seed: runs are reproducible */
    quicksort(order, t->n, &s, &rng);
}

/* Sorts each run of equal truncated keys on the exact key: truncation can merge keys that
 * differ. Runs are almost always exact ties (symmetric voxels), which cost O(run). The
 * truncated key is recomputed from the voxel's coordinates (cheap arithmetic on the per-axis
 * tables) rather than gathered from memory in sorted order (a cache miss per voxel). */
static void sort_equal_runs(const cv_keys *t, uint32_t *order, int shift) {
    key_source s = {0, 0, t};
    uint32_t rng = 0x2545F491u;
    const uint32_t n = t->n;
    uint32_t start = 0, q_start = 0;
    for (uint32_t m = 0; m <= n; m++) {
        uint32_t q = m < n ? (uint32_t)((uint64_t)(key_of_index(t, order[m]) - t->kmin) >> shift) : 0;
        if (m == n || (m > 0 && q != q_start)) {
            uint32_t len = m - start;
            if (len > 1) quicksort(order + start, len, &s, &rng);
            start = m;
        }
        if (m == start) q_start = q;
    }
}

static void prefix_sums(uint32_t *h, uint32_t buckets) {
    uint32_t sum = 0;
    for (uint32_t b = 0; b < buckets; b++) {
        uint32_t c = h[b];
        h[b] = sum;
        sum += c;
    }
}

void cv_order_radix(const cv_keys *t, uint32_t *order, uint32_t *qkey, uint32_t *tmp, uint32_t *hist) {
    const uint32_t n = t->n;
    /* Keep the top 32 bits of (key - kmin): monotone, so equal-or-ordered as the exact keys. */
    const uint64_t range = (uint64_t)(t->kmax - t->kmin);
    const int large = n >= CV_RADIX_LARGE;
    const uint64_t top = large ? 0xFFFFFFull : 0xFFFFFFFFull;
    int shift = 0;
    while (shift < 40 && (range >> shift) > top) shift++;

    if (large) {
        /* Large grids: the top 24 bits in two 12-bit passes that carry the key along with the
         * index (the second buffer pair is free by then), so that no pass gathers keys in
         * sorted order, which misses the cache on every voxel once the grid outgrows it;
         * 4096 buckets keep the scatter's write streams few. The runs of equal truncated keys
         * this leaves are short (about one voxel each) and sorted exactly below. */
        uint32_t *h0 = hist, *h1 = hist + 4096;
        for (uint32_t b = 0; b < 2 * 4096; b++) hist[b] = 0;
        uint32_t idx = 0;
        for (int32_t k = 0; k < t->nz; k++)
            for (int32_t j = 0; j < t->ny; j++)
                for (int32_t i = 0; i < t->nx; i++, idx++) {
                    uint32_t q = (uint32_t)((uint64_t)(cv_key(t, i, j, k) - t->kmin) >> shift);
                    qkey[idx] = q;
                    h0[q & 0xFFFu]++;
                    h1[q >> 12]++;
                }
        prefix_sums(h0, 4096);
        prefix_sums(h1, 4096);
        for (uint32_t v = 0; v < n; v++) {
            uint32_t q = qkey[v], pos = h0[q & 0xFFFu]++;
            order[pos] = v;
            tmp[pos] = q;
        }
        uint32_t *sorted = qkey; /* qkey is free once the first pass has carried the keys */
        for (uint32_t m = 0; m < n; m++) sorted[h1[tmp[m] >> 12]++] = order[m];
        for (uint32_t m = 0; m < n; m++) order[m] = sorted[m];
    } else {
        /* Grids that fit in cache: three 11-bit passes, gathering keys (cheap there). */
        uint32_t *h0 = hist, *h1 = hist + CV_RADIX_BUCKETS, *h2 = hist + 2 * CV_RADIX_BUCKETS;
        for (uint32_t b = 0; b < 3 * CV_RADIX_BUCKETS; b++) hist[b] = 0;
        uint32_t idx = 0;
        for (int32_t k = 0; k < t->nz; k++)
            for (int32_t j = 0; j < t->ny; j++)
                for (int32_t i = 0; i < t->nx; i++, idx++) {
                    uint32_t q = (uint32_t)((uint64_t)(cv_key(t, i, j, k) - t->kmin) >> shift);
                    qkey[idx] = q;
                    h0[q & (CV_RADIX_BUCKETS - 1)]++;
                    h1[(q >> CV_RADIX_BITS) & (CV_RADIX_BUCKETS - 1)]++;
                    h2[q >> (2 * CV_RADIX_BITS)]++;
                }
        for (int p = 0; p < 3; p++) prefix_sums(hist + p * CV_RADIX_BUCKETS, CV_RADIX_BUCKETS);
        /* Three stable scatter passes: identity -> order -> tmp -> order. */
        for (uint32_t v = 0; v < n; v++) order[h0[qkey[v] & (CV_RADIX_BUCKETS - 1)]++] = v;
        for (uint32_t m = 0; m < n; m++) {
            uint32_t v = order[m];
            tmp[h1[(qkey[v] >> CV_RADIX_BITS) & (CV_RADIX_BUCKETS - 1)]++] = v;
        }
        for (uint32_t m = 0; m < n; m++) {
            uint32_t v = tmp[m];
            order[h2[qkey[v] >> (2 * CV_RADIX_BITS)]++] = v;
        }
    }
    sort_equal_runs(t, order, shift);
}

void cv_order_slab(const cv_keys *t, uint32_t *order, uint32_t *counts) {
    const uint32_t nslabs = t->nslabs;
    for (uint32_t s = 0; s < nslabs; s++) counts[s] = 0;
    for (int32_t k = 0; k < t->nz; k++)
        for (int32_t j = 0; j < t->ny; j++)
            for (int32_t i = 0; i < t->nx; i++) {
                counts[cv_slab_of_key(t, cv_key(t, i, j, k))]++;
            }
    uint32_t sum = 0;
    for (uint32_t s = 0; s < nslabs; s++) {
        uint32_t c = counts[s];
        counts[s] = sum;
        sum += c;
    }
    uint32_t idx = 0;
    for (int32_t k = 0; k < t->nz; k++)
        for (int32_t j = 0; j < t->ny; j++)
            for (int32_t i = 0; i < t->nx; i++, idx++) {
                order[counts[cv_slab_of_key(t, cv_key(t, i, j, k))]++] = idx;
            }
}
