/* Factor a symmetric positive definite matrix with CHOLMOD and print timings.
 *
 * Input (raw little-endian binary written by bench/factor_block.rs):
 *   int64 n, int64 nnz, int32 col_ptr[n+1], int32 row_idx[nnz], double values[nnz]
 * lower triangle in compressed sparse columns (stype = -1).
 *
 * Usage: cholmod_factor FILE ORDERING   with ORDERING = metis | amd | default
 * Output (one line): ordering analyze_s factor_s solve_s nnz_L is_super
 *
 * Ordering control follows the CHOLMOD user guide (Common->nmethods, method[].ordering).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <time.h>
#include <suitesparse/cholmod.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: %s FILE metis|amd|default\n", argv[0]); return 2; }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 2; }
    int64_t n, nnz;
    if (fread(&n, 8, 1, f) != 1 || fread(&nnz, 8, 1, f) != 1) { fprintf(stderr, "bad header\n"); return 2; }
    cholmod_common c;
    cholmod_start(&c);
    if (strcmp(argv[2], "metis") == 0) {
        c.nmethods = 1; c.method[0].ordering = CHOLMOD_METIS; c.postorder = 1;
    } else if (strcmp(argv[2], "amd") == 0) {
        c.nmethods = 1; c.method[0].ordering = CHOLMOD_AMD; c.postorder = 1;
    }
    cholmod_sparse *A = cholmod_allocate_sparse(n, n, nnz, 1, 1, -1, CHOLMOD_REAL, &c);
    int32_t *p = A->p, *i = A->i; double *x = A->x;
    if (fread(p, 4, n + 1, f) != (size_t)(n + 1) || fread(i, 4, nnz, f) != (size_t)nnz
        || fread(x, 8, nnz, f) != (size_t)nnz) { fprintf(stderr, "short file\n"); return 2; }
    fclose(f);
    cholmod_dense *b = cholmod_ones(n, 1, CHOLMOD_REAL, &c);
    double t0 = now();
    cholmod_factor *L = cholmod_analyze(A, &c);
    double t1 = now();
    cholmod_factorize(A, L, &c);
    double t2 = now();
    if (c.status != CHOLMOD_OK) { fprintf(stderr, "cholmod status %d\n", c.status); return 1; }
    cholmod_dense *sol = cholmod_solve(CHOLMOD_A, L, b, &c);
    double t3 = now();
    const char *name = c.method[c.selected].ordering == CHOLMOD_METIS ? "metis"
                     : c.method[c.selected].ordering == CHOLMOD_AMD ? "amd" : "other";
    printf("%s %.4f %.4f %.4f %.0f %d %.0f\n", name, t1 - t0, t2 - t1, t3 - t2, c.lnz, (int)L->is_super,
           L->is_super ? (double)L->xsize : c.lnz);
    cholmod_free_dense(&sol, &c);
    cholmod_free_dense(&b, &c);
    cholmod_free_factor(&L, &c);
    cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
    return 0;
}
