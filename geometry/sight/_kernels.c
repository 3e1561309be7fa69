/* Compiled kernels of the sight-ray path (typed in _kernels.pyi; imported only by
 * geometry/sight/kernels.py, which falls back to their numpy twins in numpy_kernels.py).
 *
 * first_hits: rays through an Embree 4 triangle scene, sixteen at a time (rtcIntersect16,
 *   called through the address geometry/sight/embree.py resolved), each ray's first mesh and its
 *   distance computed again in double precision from the face's plane.
 * nearest_hits: first_hits for some rows of a batch of rays, from a start along each, kept
 *   where nearer than the row's nearest hit so far (geometry/sight/casting.py's bookkeeping).
 * segments_meet_boxes: the occlusion cache's test of which cached rays a moved box may touch.
 * box_exits: where rays from inside an observer's body box leave it.
 * ranks_by_length: each ray's rank by length among its target's (the staged casting's order;
 *   by the definition, ties in order: it orders rays, no share depends on it).
 * in_view: which points lie in an agent's field of view and range, without angles (every half
 *   field under 90 degrees), with the vectors from the eye and their lengths.
 *
 * The arithmetic is the numpy twins', operation for operation (built with -ffp-contract=off,
 * so that no product and sum are fused into one rounding; numpy's maximum and minimum with
 * their NaN rules): the same inputs give the same bits, which the tests check. A caster's
 * faces must index its vertices: the ray casters check them when they build (the kernels
 * trust them).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

/* numpy's maximum and minimum: a NaN on either side is the answer */
static double np_maximum(double a, double b) { return isnan(a) ? a : isnan(b) ? b : a >= b ? a : b; }
static double np_minimum(double a, double b) { return isnan(a) ? a : isnan(b) ? b : a <= b ? a : b; }

/* ---- arrays through the buffer protocol ------------------------------------------------- */

typedef struct {
    Py_buffer view;
    int held;
} Array;

enum Kind { FLOAT64, INT64, INT32_KIND, BOOL };

static const char *kind_name(enum Kind kind) {
    switch (kind) {
    case FLOAT64: return "float64";
    case INT64: return "int64";
    case BOOL: return "bool";
    default: return "int32";
    }
}

static int format_is(const char *format, enum Kind kind) {
    if (format == NULL) return 0;
    if (*format == '<' || *format == '=' || *format == '@') format++;
    if (format[0] == '\0' || format[1] != '\0') return 0;
    switch (kind) {
    case FLOAT64: return format[0] == 'd';
    case INT64: return format[0] == 'l' || format[0] == 'q';
    case BOOL: return format[0] == '?';
    default: return format[0] == 'i';
    }
}

/* Take obj as a C-contiguous array of kind, shape (rows, cols) (cols 0: one dimension;
 * rows -1: any). On failure a ValueError names the argument. */
static int take(PyObject *obj, Array *array, const char *name, enum Kind kind, int writable,
                Py_ssize_t rows, Py_ssize_t cols) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    array->held = 0;
    if (PyObject_GetBuffer(obj, &array->view, flags) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: not a C-contiguous%s %s array", name,
                     writable ? " writable" : "", kind_name(kind));
        return -1;
    }
    array->held = 1;
    Py_buffer *v = &array->view;
    int ndim = cols ? 2 : 1;
    if (!format_is(v->format, kind) || v->ndim != ndim ||
        (rows >= 0 && v->shape[0] != rows) || (cols && v->shape[1] != cols)) {
        PyErr_Format(PyExc_ValueError, "%s: expected a %s array of shape (%zd%s), got format %s, %d dimension(s)",
                     name, kind_name(kind), rows, cols ? ", 3" : ",", v->format ? v->format : "?",
                     v->ndim);
        return -1;
    }
    return 0;
}

static void release(Array *arrays, int count) {
    for (int k = 0; k < count; k++) {
        if (arrays[k].held) PyBuffer_Release(&arrays[k].view);
    }
}

static Py_ssize_t rows_of(const Array *array) { return array->view.shape[0]; }

/* ---- first_hits --------------------------------------------------------------------------- */

#define LANES 16
/* RTCRayHit16's 4-byte fields, structure of arrays (see geometry/sight/embree.py): ray org_x..z,
 * tnear, dir_x..z, time, tfar, mask, id, flags; hit Ng_x..z, u, v, primID, geomID, instID,
 * instPrimID; 24 rows so that a library built with more instance levels still writes inside. */
#define FIELDS 24
enum { ORG = 0, TNEAR = 3, DIR = 4, TIME = 7, TFAR = 8, MASK = 9, ID = 10, FLAGS = 11, PRIM = 17,
       GEOM = 18 };

typedef struct {
    union {
        float f[FIELDS][LANES];
        int32_t i[FIELDS][LANES];
    };
} __attribute__((aligned(64))) Packet;

typedef void (*Intersect16)(const int32_t *valid, void *scene, void *rayhit, void *arguments);

/* A scene to cast through: Embree's, and the double-precision meshes it was made of. */
typedef struct {
    Intersect16 intersect;
    void *scene;
    const double *offset, *vertices;
    const int64_t *faces, *owner;
    double scale, min_distance;
} Caster;

#define CASTER_ARRAYS 4

/* The caster from its tuple (intersect, scene, offset, scale, vertices, faces, owner,
 * min_distance); its arrays held in arrays[0..CASTER_ARRAYS). */
static int take_caster(PyObject *tuple, Caster *caster, Array *arrays) {
    unsigned long long intersect, scene;
    PyObject *o[4];
    if (!PyArg_ParseTuple(tuple, "KKOdOOOd;caster: (intersect, scene, offset, scale, vertices, "
                                 "faces, owner, min_distance)",
                          &intersect, &scene, &o[0], &caster->scale, &o[1], &o[2], &o[3],
                          &caster->min_distance)) {
        return -1;
    }
    if (!intersect || !scene) {
        PyErr_SetString(PyExc_ValueError, "caster: no intersect function or no scene");
        return -1;
    }
    caster->intersect = (Intersect16)(uintptr_t)intersect;
    caster->scene = (void *)(uintptr_t)scene;
    int failed = take(o[0], &arrays[0], "offset", FLOAT64, 0, 3, 0);
    failed = failed || take(o[1], &arrays[1], "vertices", FLOAT64, 0, -1, 3);
    failed = failed || take(o[2], &arrays[2], "faces", INT64, 0, -1, 3);
    Py_ssize_t m = failed ? 0 : rows_of(&arrays[2]);
    failed = failed || take(o[3], &arrays[3], "owner", INT64, 0, m, 0);
    if (failed) return -1;
    caster->offset = arrays[0].view.buf;
    caster->vertices = arrays[1].view.buf;
    caster->faces = arrays[2].view.buf;
    caster->owner = arrays[3].view.buf;
    return 0;
}

/* One ray's distance to the plane of the face it hit, in double precision (the plane through
 * the face's first vertex, normal to the cross product of its edges from it); along the plane,
 * the distance to the face's centre instead. */
static double plane_distance(const Caster *c, int64_t face, const double *o, const double *d) {
    const int64_t *f = c->faces + 3 * face;
    const double *p = c->vertices + 3 * f[0], *p1 = c->vertices + 3 * f[1],
                 *p2 = c->vertices + 3 * f[2];
    double a[3] = {p1[0] - p[0], p1[1] - p[1], p1[2] - p[2]};
    double b[3] = {p2[0] - p[0], p2[1] - p[1], p2[2] - p[2]};
    double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double along = (p[0] - o[0]) * n[0] + (p[1] - o[1]) * n[1] + (p[2] - o[2]) * n[2];
    double t = along / (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
    if (isfinite(t)) return t;
    double centre[3];
    for (int axis = 0; axis < 3; axis++) centre[axis] = (p[axis] + p1[axis] + p2[axis]) / 3.0;
    return (centre[0] - o[0]) * d[0] + (centre[1] - o[1]) * d[1] + (centre[2] - o[2]) * d[2];
}

/* Up to sixteen rays (origins o, directions d, need not be unit) through the caster: each
 * one's first mesh (-1: none) and distance (inf: none). A zero or non-finite direction, or a
 * non-finite origin, hits nothing; a hit at min_distance or nearer does not count. */
static void cast_lanes(const Caster *c, int lanes, const double (*o)[3], const double (*d)[3],
                       int64_t *index, double *distance) {
    Packet packet;
    int32_t valid[LANES];
    double unit[LANES][3];
    memset(&packet, 0, sizeof packet);
    for (int lane = 0; lane < LANES; lane++) {
        valid[lane] = 0;
        packet.i[PRIM][lane] = -1;
        packet.i[GEOM][lane] = -1;
        packet.f[TFAR][lane] = INFINITY;
        packet.i[MASK][lane] = -1;
    }
    for (int lane = 0; lane < lanes; lane++) {
        double norm = sqrt(d[lane][0] * d[lane][0] + d[lane][1] * d[lane][1] +
                           d[lane][2] * d[lane][2]);
        if (!(norm > 0) || !isfinite(norm + (o[lane][0] + o[lane][1] + o[lane][2]))) continue;
        valid[lane] = -1;
        for (int axis = 0; axis < 3; axis++) {
            unit[lane][axis] = d[lane][axis] / norm;
            packet.f[ORG + axis][lane] = (float)((o[lane][axis] - c->offset[axis]) * c->scale);
            packet.f[DIR + axis][lane] = (float)unit[lane][axis];
        }
    }
    c->intersect(valid, c->scene, &packet, NULL);
    for (int lane = 0; lane < lanes; lane++) {
        int32_t face = packet.i[PRIM][lane];
        index[lane] = -1;
        distance[lane] = INFINITY;
        if (!valid[lane] || face < 0 || packet.i[GEOM][lane] < 0) continue;
        double t = plane_distance(c, face, o[lane], unit[lane]);
        /* Embree's single precision may report a hit a hair behind the origin */
        if (t <= c->min_distance) continue;
        index[lane] = c->owner[face];
        distance[lane] = t;
    }
}

static void first_hits_run(const Caster *c, Py_ssize_t count, const double *origins,
                           const double *directions, int64_t *index, double *distance) {
    for (Py_ssize_t start = 0; start < count; start += LANES) {
        int lanes = (int)(count - start < LANES ? count - start : LANES);
        cast_lanes(c, lanes, (const double (*)[3])(origins + 3 * start),
                   (const double (*)[3])(directions + 3 * start), index + start,
                   distance + start);
    }
}

static PyObject *first_hits(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *tuple, *o[4];
    if (!PyArg_ParseTuple(args, "O!OOOO", &PyTuple_Type, &tuple, &o[0], &o[1], &o[2], &o[3])) {
        return NULL;
    }
    Caster caster;
    Array a[CASTER_ARRAYS + 4];
    memset(a, 0, sizeof a);
    Array *mine = a + CASTER_ARRAYS;
    int failed = take_caster(tuple, &caster, a);
    failed = failed || take(o[0], &mine[0], "origins", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&mine[0]);
    failed = failed || take(o[1], &mine[1], "directions", FLOAT64, 0, n, 3);
    failed = failed || take(o[2], &mine[2], "index", INT64, 1, n, 0);
    failed = failed || take(o[3], &mine[3], "distance", FLOAT64, 1, n, 0);
    if (!failed) {
        Py_BEGIN_ALLOW_THREADS
        first_hits_run(&caster, n, mine[0].view.buf, mine[1].view.buf, mine[2].view.buf,
                       mine[3].view.buf);
        Py_END_ALLOW_THREADS
    }
    release(a, CASTER_ARRAYS + 4);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

/* ---- nearest_hits ----------------------------------------------------------------------- */

typedef struct {
    const double *origins, *directions, *starts;
    const int64_t *rows, *targets;
    double *best;
    uint8_t *best_is_target;
    Py_ssize_t count;
} Nearest;

/* For each selected row: its ray, from starts[i] along it when given, through the caster;
 * where the hit (its distance from the ray's origin) is nearer than best[row], best takes
 * it and best_is_target says whether the mesh hit is targets[i]. */
static void nearest_run(const Caster *c, const Nearest *job) {
    double o[LANES][3], d[LANES][3], distance[LANES];
    int64_t index[LANES];
    for (Py_ssize_t start = 0; start < job->count; start += LANES) {
        int lanes = (int)(job->count - start < LANES ? job->count - start : LANES);
        for (int lane = 0; lane < lanes; lane++) {
            int64_t row = job->rows[start + lane];
            const double *origin = job->origins + 3 * row, *direction = job->directions + 3 * row;
            double travelled = job->starts ? job->starts[start + lane] : 0.0;
            for (int axis = 0; axis < 3; axis++) {
                d[lane][axis] = direction[axis];
                o[lane][axis] = job->starts ? origin[axis] + direction[axis] * travelled
                                            : origin[axis];
            }
        }
        cast_lanes(c, lanes, (const double (*)[3])o, (const double (*)[3])d, index, distance);
        for (int lane = 0; lane < lanes; lane++) {
            int64_t row = job->rows[start + lane];
            double t = job->starts ? distance[lane] + job->starts[start + lane] : distance[lane];
            if (t < job->best[row]) {
                job->best[row] = t;
                job->best_is_target[row] = index[lane] == job->targets[start + lane];
            }
        }
    }
}

static PyObject *nearest_hits(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *tuple, *o[7];
    if (!PyArg_ParseTuple(args, "O!OOOOOOO", &PyTuple_Type, &tuple, &o[0], &o[1], &o[2], &o[3],
                          &o[4], &o[5], &o[6])) {
        return NULL;
    }
    Caster caster;
    Array a[CASTER_ARRAYS + 7];
    memset(a, 0, sizeof a);
    Array *mine = a + CASTER_ARRAYS;
    int failed = take_caster(tuple, &caster, a);
    failed = failed || take(o[0], &mine[0], "origins", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&mine[0]);
    failed = failed || take(o[1], &mine[1], "directions", FLOAT64, 0, n, 3);
    failed = failed || take(o[2], &mine[2], "rows", INT64, 0, -1, 0);
    Py_ssize_t k = failed ? 0 : rows_of(&mine[2]);
    int from_origins = o[3] == Py_None;
    failed = failed || (!from_origins && take(o[3], &mine[3], "starts", FLOAT64, 0, k, 0));
    failed = failed || take(o[4], &mine[4], "targets", INT64, 0, k, 0);
    failed = failed || take(o[5], &mine[5], "best", FLOAT64, 1, n, 0);
    failed = failed || take(o[6], &mine[6], "best_is_target", BOOL, 1, n, 0);
    if (!failed) {
        const int64_t *rows = mine[2].view.buf;
        for (Py_ssize_t i = 0; i < k; i++) {
            if (rows[i] < 0 || rows[i] >= n) {
                PyErr_Format(PyExc_ValueError, "rows: row %zd is %lld, not one of the %zd rays",
                             i, (long long)rows[i], n);
                failed = 1;
                break;
            }
        }
    }
    if (!failed) {
        Nearest job = {
            .origins = mine[0].view.buf,
            .directions = mine[1].view.buf,
            .rows = mine[2].view.buf,
            .starts = from_origins ? NULL : mine[3].view.buf,
            .targets = mine[4].view.buf,
            .best = mine[5].view.buf,
            .best_is_target = mine[6].view.buf,
            .count = k,
        };
        Py_BEGIN_ALLOW_THREADS
        nearest_run(&caster, &job);
        Py_END_ALLOW_THREADS
    }
    release(a, CASTER_ARRAYS + 7);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

/* ---- in_view ---------------------------------------------------------------------------- */

typedef struct {
    const double *eyes, *rotations, *tan2, *ranges, *points;
    const int64_t *sizes;
    double vertical_tan2;
    Py_ssize_t queries;
    double *vectors, *lengths;
    int64_t *kept;
} InView;

/* Below 90 degrees an angle test needs no angle: atan2(|b|, a) <= h is a > 0 and
 * b^2 <= a^2 tan^2 h (the vertical one, from the horizontal plane, likewise). */
static Py_ssize_t in_view_run(const InView *job) {
    Py_ssize_t point = 0, kept = 0;
    for (Py_ssize_t q = 0; q < job->queries; q++) {
        const double *eye = job->eyes + 3 * q, *r = job->rotations + 9 * q;
        double tan2 = job->tan2[q], range = job->ranges[q];
        for (int64_t k = 0; k < job->sizes[q]; k++, point++) {
            const double *p = job->points + 3 * point;
            double v[3] = {p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]};
            double length = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            /* the vector in the head's frame (x along the gaze): v @ rotation */
            double x = v[0] * r[0] + v[1] * r[3] + v[2] * r[6];
            double y = v[0] * r[1] + v[1] * r[4] + v[2] * r[7];
            double z = v[0] * r[2] + v[1] * r[5] + v[2] * r[8];
            double xx = x * x, yy = y * y;
            /* without branches: every point written at the next free row, which only a
             * point in view keeps */
            int inside = (x > 0) & (yy <= xx * tan2) &
                         (z * z <= (xx + yy) * job->vertical_tan2) & (length <= range) &
                         (length > 0);
            double *row = job->vectors + 3 * kept;
            row[0] = v[0];
            row[1] = v[1];
            row[2] = v[2];
            job->lengths[kept] = length;
            job->kept[kept] = point;
            kept += inside;
        }
    }
    return kept;
}

static PyObject *in_view(PyObject *self, PyObject *args) {
    (void)self;
    double vertical_tan2;
    PyObject *o[9];
    if (!PyArg_ParseTuple(args, "OOOOdOOOOO", &o[0], &o[1], &o[2], &o[3], &vertical_tan2, &o[4],
                          &o[5], &o[6], &o[7], &o[8])) {
        return NULL;
    }
    Array a[9];
    memset(a, 0, sizeof a);
    int failed = take(o[0], &a[0], "eyes", FLOAT64, 0, -1, 3);
    Py_ssize_t q = failed ? 0 : rows_of(&a[0]);
    failed = failed || take(o[1], &a[1], "rotations", FLOAT64, 0, 3 * q, 3);
    failed = failed || take(o[2], &a[2], "tan2", FLOAT64, 0, q, 0);
    failed = failed || take(o[3], &a[3], "ranges", FLOAT64, 0, q, 0);
    failed = failed || take(o[4], &a[4], "sizes", INT64, 0, q, 0);
    failed = failed || take(o[5], &a[5], "points", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&a[5]);
    failed = failed || take(o[6], &a[6], "vectors", FLOAT64, 1, n, 3);
    failed = failed || take(o[7], &a[7], "lengths", FLOAT64, 1, n, 0);
    failed = failed || take(o[8], &a[8], "kept", INT64, 1, n, 0);
    if (!failed) {
        const int64_t *sizes = a[4].view.buf;
        Py_ssize_t total = 0;
        for (Py_ssize_t k = 0; k < q; k++) {
            if (sizes[k] < 0) total = -1 - n;
            if (total >= 0) total += sizes[k];
        }
        if (total != n) {
            PyErr_Format(PyExc_ValueError, "sizes: they add up to %zd points, not the %zd given",
                         total, n);
            failed = 1;
        }
    }
    if (failed) {
        release(a, 9);
        return NULL;
    }
    InView job = {
        .eyes = a[0].view.buf,
        .rotations = a[1].view.buf,
        .tan2 = a[2].view.buf,
        .ranges = a[3].view.buf,
        .vertical_tan2 = vertical_tan2,
        .sizes = a[4].view.buf,
        .points = a[5].view.buf,
        .queries = q,
        .vectors = a[6].view.buf,
        .lengths = a[7].view.buf,
        .kept = a[8].view.buf,
    };
    Py_ssize_t kept;
    Py_BEGIN_ALLOW_THREADS
    kept = in_view_run(&job);
    Py_END_ALLOW_THREADS
    release(a, 9);
    return PyLong_FromSsize_t(kept);
}

/* ---- segments_meet_boxes ---------------------------------------------------------------- */

/* Whether each segment start -> ends[k] comes within radii[k] of one of the boxes (rows 2j and
 * 2j + 1: box j's lo and hi): the slab test of geometry/sight/occlusion_cache.py, operation for
 * operation. */
static void segments_run(const double *start, const double *ends, const double *radii,
                         Py_ssize_t count, const double *boxes, Py_ssize_t box_count,
                         uint8_t *meets) {
    for (Py_ssize_t k = 0; k < count; k++) {
        double inverse[3];
        for (int axis = 0; axis < 3; axis++) {
            double direction = ends[3 * k + axis] - start[axis];
            inverse[axis] = 1.0 / (direction == 0.0 ? 1e-300 : direction);
        }
        double widen = radii[k];
        uint8_t meet = 0;
        for (Py_ssize_t j = 0; j < box_count && !meet; j++) {
            const double *lo = boxes + 6 * j, *hi = lo + 3;
            double near = 0.0, far = 1.0;
            for (int axis = 0; axis < 3; axis++) {
                double a = (lo[axis] - widen - start[axis]) * inverse[axis];
                double b = (hi[axis] + widen - start[axis]) * inverse[axis];
                near = np_maximum(near, np_minimum(a, b));
                far = np_minimum(far, np_maximum(a, b));
            }
            meet = near <= far;
        }
        meets[k] = meet;
    }
}

static PyObject *segments_meet_boxes(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[5];
    if (!PyArg_ParseTuple(args, "OOOOO", &o[0], &o[1], &o[2], &o[3], &o[4])) return NULL;
    Array a[5];
    memset(a, 0, sizeof a);
    int failed = take(o[0], &a[0], "start", FLOAT64, 0, 3, 0);
    failed = failed || take(o[1], &a[1], "ends", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&a[1]);
    failed = failed || take(o[2], &a[2], "radii", FLOAT64, 0, n, 0);
    failed = failed || take(o[3], &a[3], "boxes", FLOAT64, 0, -1, 3);
    Py_ssize_t rows = failed ? 0 : rows_of(&a[3]);
    if (!failed && rows % 2) {
        PyErr_Format(PyExc_ValueError, "boxes: %zd rows, not a lo and a hi per box", rows);
        failed = 1;
    }
    failed = failed || take(o[4], &a[4], "meets", BOOL, 1, n, 0);
    if (!failed) {
        Py_BEGIN_ALLOW_THREADS
        segments_run(a[0].view.buf, a[1].view.buf, a[2].view.buf, n, a[3].view.buf, rows / 2,
                     a[4].view.buf);
        Py_END_ALLOW_THREADS
    }
    release(a, 5);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

/* ---- box_exits --------------------------------------------------------------------------- */

/* How far each ray, from inside a box centred on the origin (half sizes halves[k]), goes before
 * it leaves it: geometry/sight/rays.py's arithmetic, NaN and all (a zero direction component on the
 * box's face gives NaN, taken as never leaving along that axis). */
static void box_exits_run(const double *origins, const double *directions, const double *halves,
                          Py_ssize_t count, double *exits) {
    for (Py_ssize_t k = 0; k < count; k++) {
        double least = 0.0;
        for (int axis = 0; axis < 3; axis++) {
            double o = origins[3 * k + axis], d = directions[3 * k + axis];
            double h = halves[3 * k + axis];
            double a = (h - o) / d, b = (-h - o) / d;
            double far = isnan(a) ? INFINITY : np_maximum(a, b);
            least = axis == 0 ? far : np_minimum(least, far);
        }
        exits[k] = least;
    }
}

static PyObject *box_exits(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[4];
    if (!PyArg_ParseTuple(args, "OOOO", &o[0], &o[1], &o[2], &o[3])) return NULL;
    Array a[4];
    memset(a, 0, sizeof a);
    int failed = take(o[0], &a[0], "origins", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&a[0]);
    failed = failed || take(o[1], &a[1], "directions", FLOAT64, 0, n, 3);
    failed = failed || take(o[2], &a[2], "halves", FLOAT64, 0, n, 3);
    failed = failed || take(o[3], &a[3], "exits", FLOAT64, 1, n, 0);
    if (!failed) {
        Py_BEGIN_ALLOW_THREADS
        box_exits_run(a[0].view.buf, a[1].view.buf, a[2].view.buf, n, a[3].view.buf);
        Py_END_ALLOW_THREADS
    }
    release(a, 4);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

/* ---- ranks_by_length -------------------------------------------------------------------- */

/* Each ray's rank by length (the shortest 0; equal lengths in their order) among the rays of
 * its group, the groups' rays contiguous: an insertion sort per group (a target's rays are a
 * handful). */
static void ranks_run(const int64_t *groups, const double *lengths, Py_ssize_t count,
                      int64_t *ranks, int64_t *order) {
    Py_ssize_t start = 0;
    while (start < count) {
        Py_ssize_t end = start + 1;
        while (end < count && groups[end] == groups[start]) end++;
        for (Py_ssize_t k = start; k < end; k++) {
            Py_ssize_t j = k;
            while (j > start && lengths[order[j - 1]] > lengths[k]) {
                order[j] = order[j - 1];
                j--;
            }
            order[j] = k;
        }
        for (Py_ssize_t k = start; k < end; k++) ranks[order[k]] = k - start;
        start = end;
    }
}

static PyObject *ranks_by_length(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[3];
    if (!PyArg_ParseTuple(args, "OOO", &o[0], &o[1], &o[2])) return NULL;
    Array a[3];
    memset(a, 0, sizeof a);
    int failed = take(o[0], &a[0], "groups", INT64, 0, -1, 0);
    Py_ssize_t n = failed ? 0 : rows_of(&a[0]);
    failed = failed || take(o[1], &a[1], "lengths", FLOAT64, 0, n, 0);
    failed = failed || take(o[2], &a[2], "ranks", INT64, 1, n, 0);
    int64_t *order = NULL;
    if (!failed && n) {
        order = PyMem_Malloc(n * sizeof *order);
        if (order == NULL) {
            PyErr_NoMemory();
            failed = 1;
        }
    }
    if (!failed) {
        Py_BEGIN_ALLOW_THREADS
        ranks_run(a[0].view.buf, a[1].view.buf, n, a[2].view.buf, order);
        Py_END_ALLOW_THREADS
    }
    PyMem_Free(order);
    release(a, 3);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

/* ---- module ------------------------------------------------------------------------------- */

static PyMethodDef methods[] = {
    {"first_hits", first_hits, METH_VARARGS,
     "first_hits(caster, origins, directions, index, distance): each ray's first mesh (-1: "
     "none) and distance (inf: none), written into index and distance."},
    {"nearest_hits", nearest_hits, METH_VARARGS,
     "nearest_hits(caster, origins, directions, rows, starts, targets, best, best_is_target): "
     "the rays of rows, from starts along them (None: their origins); where a hit is nearer "
     "than best[row], best takes its distance and best_is_target whether it is targets[i]."},
    {"segments_meet_boxes", segments_meet_boxes, METH_VARARGS,
     "segments_meet_boxes(start, ends, radii, boxes, meets): whether each segment from start "
     "to ends[k] comes within radii[k] of one of the boxes (rows 2j, 2j + 1: lo and hi)."},
    {"box_exits", box_exits, METH_VARARGS,
     "box_exits(origins, directions, halves, exits): how far each ray goes from inside a box "
     "centred on the origin before it leaves it, written into exits."},
    {"ranks_by_length", ranks_by_length, METH_VARARGS,
     "ranks_by_length(groups, lengths, ranks): each ray's rank by length among its group's "
     "(the groups' rays contiguous; equal lengths in their order), written into ranks."},
    {"in_view", in_view, METH_VARARGS,
     "in_view(eyes, rotations, tan2, ranges, vertical_tan2, sizes, points, vectors, lengths, "
     "kept) -> count: of each query's points, those in its field of view and range (their "
     "vectors from the eye, lengths, indices), written to the first count rows."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "geometry.sight._kernels",
    "Compiled kernels of the sight-ray path (see geometry/sight/_kernels.pyi).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__kernels(void) { return PyModule_Create(&module); }
