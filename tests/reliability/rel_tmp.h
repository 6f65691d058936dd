/* rel_tmp.h: temp folders and generated big inputs for the reliability
 * tests (POSIX). Header-only. */
#ifndef REL_TMP_H
#define REL_TMP_H

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rel_scene.h"

/* Create a fresh temp folder into out[size] ("/tmp/emgyro-rel-XXXXXX", or
 * under $TMPDIR). Returns 0 or -1. */
static inline int rel_tmpdir(char *out, size_t size)
{
    const char *base = getenv("TMPDIR");
    if (!base || !base[0]) base = "/tmp";
    snprintf(out, size, "%s/emgyro-rel-XXXXXX", base);
    return mkdtemp(out) ? 0 : -1;
}

/* Remove the files in `dir` (one level) and the folder itself. */
static inline void rel_rmdir(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        char p[4096];
        while ((e = readdir(d)) != NULL) {
            if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
            int n = snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            if (n < 0 || (size_t)n >= sizeof p) continue;
            struct stat sb;
            if (lstat(p, &sb) == 0 && S_ISDIR(sb.st_mode)) {
                rel_rmdir(p);
            } else {
                unlink(p);
            }
        }
        closedir(d);
    }
    rmdir(dir);
}

/* Write `len` bytes of `text` to `path`. Returns 0 or -1. */
static inline int rel_write_file(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t n = fwrite(text, 1, len, f);
    return (fclose(f) == 0 && n == len) ? 0 : -1;
}

/* 10^6 gyros: {"gyros": [{}, {}, ...]} (3 MB, under the file size limit,
 * so the gyro count is what is refused). malloc'd. */
static inline char *rel_many_gyros_text(size_t *len_out)
{
    const size_t count = 1000000;
    size_t cap = 32 + 3 * count;
    char *s = malloc(cap);
    if (!s) abort();
    size_t n = (size_t)snprintf(s, cap, "{\"gyros\": [");
    for (size_t i = 0; i < count; ++i) {
        if (i) s[n++] = ',';
        s[n++] = '{';
        s[n++] = '}';
    }
    n += (size_t)snprintf(s + n, cap - n, "]}\n");
    *len_out = n;
    return s;
}

/* {"gyros": [[[[ ... ]]]]} nested `depth` deep. malloc'd. */
static inline char *rel_deep_text(size_t depth, size_t *len_out)
{
    size_t cap = 16 + 2 * depth;
    char *s = malloc(cap);
    if (!s) abort();
    size_t n = (size_t)snprintf(s, cap, "{\"gyros\": ");
    for (size_t i = 0; i < depth; ++i) s[n++] = '[';
    for (size_t i = 0; i < depth; ++i) s[n++] = ']';
    s[n++] = '}';
    s[n] = '\0';
    *len_out = n;
    return s;
}

/* A 100 MB file at `path`: the valid test scene followed by spaces (valid
 * JSON, only too large). Written in 1 MB blocks. Returns 0 or -1. */
static inline int rel_write_huge_file(const char *path)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    char *scene = rel_scene_text(REL_NONE, NULL, NULL);
    int bad = fputs(scene, f) < 0;
    free(scene);
    static char block[1 << 20];
    memset(block, ' ', sizeof block);
    for (int i = 0; i < 100 && !bad; ++i) bad = fwrite(block, 1, sizeof block, f) != sizeof block;
    return (fclose(f) == 0 && !bad) ? 0 : -1;
}

#endif
