/* D* Lite's hot loop in C: the same algorithm, step for step, as robot_core/planning/dstar_lite.py.
 *
 * The pure-Python planner is the reference; this engine is an optional build product of
 * `pip install` (setup.py, Extension(optional=True)). It keeps g, rhs, the priority queue and
 * the traversability of the planning map in C arrays and generates the 8-connected edges on
 * the fly with the rule of robot_core/planning/grid.py (N, S, W, E, NW, NE, SW, SE; a diagonal
 * needs both orthogonal cells it passes between; a lethal cell has no edges). Costs are the
 * same integers (1000 / 1414, octile heuristic, INF = 2**40), and the queue orders entries by
 * (k1, k2, cell) exactly as the Python heap orders its packed ints, with the same lazy
 * deletion, so both expand the same vertices in the same order and extract the same path
 * (tests/planning/test_dstar_compiled.py checks that on random maps and change sequences).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define ORTH 1000
#define DIAG 1414
#define DIAG_EXTRA (DIAG - ORTH)
#define INF_COST ((int64_t)1 << 40)
#define COST_DEN 504 /* 2 * (MARGIN - 1): grid.py's _COST_DEN */

typedef struct {
    int64_t k1;
    int64_t k2;
    int32_t u;
} Entry;

typedef struct {
    PyObject_HEAD
    int32_t h, w, n;
    uint8_t *trav;
    int64_t *pen; /* per cell its cost penalty 0..252 (grid.py cell_penalties) */
    int64_t weight; /* PlannerConfig.cost_weight */
    int64_t *g;
    int64_t *rhs;
    int64_t *qk1; /* the key a cell is queued under; qk1 = -1: not queued */
    int64_t *qk2;
    uint32_t *seen; /* path extraction: seen[i] == stamp means visited in this walk */
    uint32_t stamp;
    Entry *heap;
    Py_ssize_t heap_len, heap_cap;
    int64_t km;
    int32_t goal;
} Engine;

static inline int entry_less(const Entry *a, const Entry *b) {
    if (a->k1 != b->k1) return a->k1 < b->k1;
    if (a->k2 != b->k2) return a->k2 < b->k2;
    return a->u < b->u;
}

static int heap_push(Engine *e, Entry x) {
    if (e->heap_len == e->heap_cap) {
        Py_ssize_t cap = e->heap_cap ? 2 * e->heap_cap : 1024;
        Entry *grown = (Entry *)realloc(e->heap, (size_t)cap * sizeof(Entry));
        if (grown == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        e->heap = grown;
        e->heap_cap = cap;
    }
    Py_ssize_t i = e->heap_len++;
    while (i > 0) {
        Py_ssize_t parent = (i - 1) >> 1;
        if (!entry_less(&x, &e->heap[parent])) break;
        e->heap[i] = e->heap[parent];
        i = parent;
    }
    e->heap[i] = x;
    return 0;
}

static void heap_pop(Engine *e) {
    Entry last = e->heap[--e->heap_len];
    Py_ssize_t n = e->heap_len, i = 0;
    if (n == 0) return;
    for (;;) {
        Py_ssize_t child = 2 * i + 1;
        if (child >= n) break;
        if (child + 1 < n && entry_less(&e->heap[child + 1], &e->heap[child])) child++;
        if (!entry_less(&e->heap[child], &last)) break;
        e->heap[i] = e->heap[child];
        i = child;
    }
    e->heap[i] = last;
}

static inline int64_t octile(int32_t w, int32_t a, int32_t b) {
    int32_t ar = a / w, ac = a % w, br = b / w, bc = b % w;
    int64_t dr = ar > br ? ar - br : br - ar;
    int64_t dc = ac > bc ? ac - bc : bc - ac;
    return dr > dc ? ORTH * dr + DIAG_EXTRA * dc : ORTH * dc + DIAG_EXTRA * dr;
}

/* grid.py edge_cost: base + base * weight * (pen_a + pen_b) // 504 (all non-negative). */
#define EDGE(v, base)                                                                     \
    do {                                                                                  \
        out_v[k] = (v);                                                                   \
        out_c[k++] = (base) + ((base) * e->weight * (pu + e->pen[(v)])) / COST_DEN;       \
    } while (0)

/* The edges out of u in grid.py's order; returns how many (0 for a lethal cell). */
static inline int edges(const Engine *e, int32_t u, int32_t *out_v, int64_t *out_c) {
    const uint8_t *t = e->trav;
    int32_t w = e->w, h = e->h;
    if (!t[u]) return 0;
    int32_t r = u / w, c = u % w;
    int k = 0;
    int64_t pu = e->pen[u];
    int hn = r > 0, hs = r < h - 1, hw = c > 0, he = c < w - 1;
    int tn = hn && t[u - w], ts = hs && t[u + w], tw = hw && t[u - 1], te = he && t[u + 1];
    if (tn) EDGE(u - w, ORTH);
    if (ts) EDGE(u + w, ORTH);
    if (tw) EDGE(u - 1, ORTH);
    if (te) EDGE(u + 1, ORTH);
    if (tn) {
        if (tw && t[u - w - 1]) EDGE(u - w - 1, DIAG);
        if (te && t[u - w + 1]) EDGE(u - w + 1, DIAG);
    }
    if (ts) {
        if (tw && t[u + w - 1]) EDGE(u + w - 1, DIAG);
        if (te && t[u + w + 1]) EDGE(u + w + 1, DIAG);
    }
    return k;
}

/* UpdateVertex(u) with start s: requeue under its fresh key if inconsistent, else dequeue. */
static inline int update_vertex(Engine *e, int32_t u, int32_t s) {
    int64_t gu = e->g[u], ru = e->rhs[u];
    if (gu != ru) {
        int64_t m = gu < ru ? gu : ru;
        int64_t k1 = m + octile(e->w, s, u) + e->km;
        if (e->qk1[u] != k1 || e->qk2[u] != m) {
            e->qk1[u] = k1;
            e->qk2[u] = m;
            Entry x = {k1, m, u};
            return heap_push(e, x);
        }
    } else {
        e->qk1[u] = -1;
    }
    return 0;
}

static int64_t best_successor(const Engine *e, int32_t u) {
    int32_t vs[8];
    int64_t cs[8];
    int k = edges(e, u, vs, cs);
    int64_t best = INF_COST;
    for (int j = 0; j < k; j++) {
        int64_t gv = e->g[vs[j]];
        if (gv < INF_COST && cs[j] + gv < best) best = cs[j] + gv;
    }
    return best;
}

static void engine_free_arrays(Engine *e) {
    free(e->trav);
    free(e->pen);
    e->pen = NULL;
    free(e->g);
    free(e->rhs);
    free(e->qk1);
    free(e->qk2);
    free(e->seen);
    free(e->heap);
    e->trav = NULL;
    e->g = e->rhs = e->qk1 = e->qk2 = NULL;
    e->seen = NULL;
    e->heap = NULL;
    e->heap_len = e->heap_cap = 0;
}

static void Engine_dealloc(Engine *e) {
    engine_free_arrays(e);
    Py_TYPE(e)->tp_free((PyObject *)e);
}

static int Engine_init(Engine *e, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"height", "width", "cost_weight", NULL};
    int h, w;
    long long weight = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "ii|L", kwlist, &h, &w, &weight)) return -1;
    if (weight < 0 || weight > 1000000) {
        PyErr_Format(PyExc_ValueError, "cost_weight %lld is not in 0..1000000", weight);
        return -1;
    }
    if (h <= 0 || w <= 0 || (int64_t)h * w > INT32_MAX / 2) {
        PyErr_Format(PyExc_ValueError, "map of %d x %d cells is not supported", h, w);
        return -1;
    }
    engine_free_arrays(e);
    e->h = h;
    e->w = w;
    e->n = h * w;
    size_t n = (size_t)e->n;
    e->trav = (uint8_t *)calloc(n, 1);
    e->pen = (int64_t *)calloc(n, sizeof(int64_t));
    e->weight = weight;
    e->g = (int64_t *)malloc(n * sizeof(int64_t));
    e->rhs = (int64_t *)malloc(n * sizeof(int64_t));
    e->qk1 = (int64_t *)malloc(n * sizeof(int64_t));
    e->qk2 = (int64_t *)malloc(n * sizeof(int64_t));
    e->seen = (uint32_t *)calloc(n, sizeof(uint32_t));
    if (!e->trav || !e->pen || !e->g || !e->rhs || !e->qk1 || !e->qk2 || !e->seen) {
        engine_free_arrays(e);
        PyErr_NoMemory();
        return -1;
    }
    e->stamp = 0;
    e->km = 0;
    e->goal = -1;
    return 0;
}

static int check_cell(const Engine *e, long long i, const char *what) {
    if (i < 0 || i >= e->n) {
        PyErr_Format(PyExc_IndexError, "%s cell %lld is outside the %d-cell map", what, i, e->n);
        return -1;
    }
    return 0;
}

/* set_trav(mask): copy the traversability (any buffer of n bytes, nonzero = traversable). */
static PyObject *Engine_set_trav(Engine *e, PyObject *arg) {
    Py_buffer view;
    if (PyObject_GetBuffer(arg, &view, PyBUF_C_CONTIGUOUS) < 0) return NULL;
    if (view.len != e->n || view.itemsize != 1) {
        PyErr_Format(PyExc_ValueError, "traversability needs %d one-byte cells, got %zd bytes",
                     e->n, view.len);
        PyBuffer_Release(&view);
        return NULL;
    }
    const uint8_t *src = (const uint8_t *)view.buf;
    for (int32_t i = 0; i < e->n; i++) e->trav[i] = src[i] != 0;
    PyBuffer_Release(&view);
    Py_RETURN_NONE;
}

/* set_pen(penalties): copy the cost penalties (a C-contiguous int64 buffer of n cells). */
static PyObject *Engine_set_pen(Engine *e, PyObject *arg) {
    Py_buffer view;
    if (PyObject_GetBuffer(arg, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return NULL;
    if (view.len != (Py_ssize_t)e->n * 8 || view.itemsize != 8 || view.format == NULL ||
        (strcmp(view.format, "l") != 0 && strcmp(view.format, "q") != 0)) {
        PyErr_Format(PyExc_ValueError, "penalties need %d int64 cells", e->n);
        PyBuffer_Release(&view);
        return NULL;
    }
    const int64_t *src = (const int64_t *)view.buf;
    for (int32_t i = 0; i < e->n; i++) {
        if (src[i] < 0 || src[i] > 252) {
            PyBuffer_Release(&view);
            PyErr_Format(PyExc_ValueError, "cell %d: penalty %lld is not in 0..252", i,
                         (long long)src[i]);
            return NULL;
        }
        e->pen[i] = src[i];
    }
    PyBuffer_Release(&view);
    Py_RETURN_NONE;
}

/* initialise(s, t): a new search towards goal t with the robot at s (k_m = 0). */
static PyObject *Engine_initialise(Engine *e, PyObject *args) {
    long long s, t;
    if (!PyArg_ParseTuple(args, "LL", &s, &t)) return NULL;
    if (check_cell(e, s, "start") < 0 || check_cell(e, t, "goal") < 0) return NULL;
    for (int32_t i = 0; i < e->n; i++) {
        e->g[i] = INF_COST;
        e->rhs[i] = INF_COST;
        e->qk1[i] = -1;
        e->qk2[i] = 0;
    }
    e->km = 0;
    e->goal = (int32_t)t;
    e->heap_len = 0;
    e->rhs[t] = 0;
    if (update_vertex(e, (int32_t)t, (int32_t)s) < 0) return NULL;
    Py_RETURN_NONE;
}

/* move_start(last, s): k_m += h(last, s). */
static PyObject *Engine_move_start(Engine *e, PyObject *args) {
    long long last, s;
    if (!PyArg_ParseTuple(args, "LL", &last, &s)) return NULL;
    if (check_cell(e, last, "last start") < 0 || check_cell(e, s, "start") < 0) return NULL;
    e->km += octile(e->w, (int32_t)last, (int32_t)s);
    Py_RETURN_NONE;
}

/* apply_pending(cells, s): rhs of every cell whose edges changed, recomputed; requeued. */
static PyObject *Engine_apply_pending(Engine *e, PyObject *args) {
    PyObject *cells;
    long long s;
    if (!PyArg_ParseTuple(args, "OL", &cells, &s)) return NULL;
    if (check_cell(e, s, "start") < 0) return NULL;
    PyObject *it = PyObject_GetIter(cells);
    if (it == NULL) return NULL;
    PyObject *item;
    while ((item = PyIter_Next(it)) != NULL) {
        long long u = PyLong_AsLongLong(item);
        Py_DECREF(item);
        if ((u == -1 && PyErr_Occurred()) || check_cell(e, u, "changed") < 0) {
            Py_DECREF(it);
            return NULL;
        }
        if (u != e->goal) e->rhs[u] = best_successor(e, (int32_t)u);
        if (update_vertex(e, (int32_t)u, (int32_t)s) < 0) {
            Py_DECREF(it);
            return NULL;
        }
    }
    Py_DECREF(it);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
}

/* compute(s) -> expansions: ComputeShortestPath towards the start s. */
static PyObject *Engine_compute(Engine *e, PyObject *arg) {
    long long s_ll = PyLong_AsLongLong(arg);
    if ((s_ll == -1 && PyErr_Occurred()) || check_cell(e, s_ll, "start") < 0) return NULL;
    int32_t s = (int32_t)s_ll, w = e->w, goal = e->goal;
    int64_t *g = e->g, *rhs = e->rhs;
    long long expansions = 0;
    int32_t vs[8], xs[8];
    int64_t cs[8], cxs[8];
    int64_t gs = g[s], rs = rhs[s];
    int64_t ms = gs < rs ? gs : rs;
    int64_t sk1 = ms + e->km, sk2 = ms;
    while (e->heap_len > 0) {
        Entry top = e->heap[0];
        int32_t u = top.u;
        if (e->qk1[u] != top.k1 || e->qk2[u] != top.k2) { /* stale */
            heap_pop(e);
            continue;
        }
        int below = top.k1 < sk1 || (top.k1 == sk1 && top.k2 < sk2);
        if (!(below || rs > gs)) break;
        int64_t gu = g[u], ru = rhs[u];
        int64_t m = gu < ru ? gu : ru;
        int64_t fk1 = m + octile(w, s, u) + e->km;
        if (top.k1 < fk1 || (top.k1 == fk1 && top.k2 < m)) { /* key grew (k_m): requeue */
            heap_pop(e);
            e->qk1[u] = fk1;
            e->qk2[u] = m;
            Entry x = {fk1, m, u};
            if (heap_push(e, x) < 0) return NULL;
            continue;
        }
        heap_pop(e);
        e->qk1[u] = -1;
        expansions++;
        int k = edges(e, u, vs, cs);
        if (gu > ru) {
            g[u] = ru;
            for (int j = 0; j < k; j++) {
                int32_t v = vs[j];
                if (v != goal && cs[j] + ru < rhs[v]) {
                    rhs[v] = cs[j] + ru;
                    if (update_vertex(e, v, s) < 0) return NULL;
                }
            }
        } else {
            g[u] = INF_COST;
            for (int j = 0; j < k; j++) {
                int32_t v = vs[j];
                if (v != goal && rhs[v] == cs[j] + gu) {
                    int kx = edges(e, v, xs, cxs);
                    int64_t best = INF_COST;
                    for (int q = 0; q < kx; q++) {
                        int64_t gx = g[xs[q]];
                        if (gx < INF_COST && cxs[q] + gx < best) best = cxs[q] + gx;
                    }
                    rhs[v] = best;
                    if (update_vertex(e, v, s) < 0) return NULL;
                }
            }
            if (update_vertex(e, u, s) < 0) return NULL;
        }
        gs = g[s];
        rs = rhs[s];
        ms = gs < rs ? gs : rs;
        sk1 = ms + e->km;
        sk2 = ms;
    }
    return PyLong_FromLongLong(expansions);
}

/* extract(s, t, cap) -> (status, cells, cost, stuck_at): the greedy walk of dstar_lite.py's
 * _walk (ties to the straight-on successor). status 0: found; 1: longer than cap; 2: stuck
 * (no successor, or one already on the path) at stuck_at. */
static PyObject *Engine_extract(Engine *e, PyObject *args) {
    long long s_ll, t_ll, cap;
    if (!PyArg_ParseTuple(args, "LLL", &s_ll, &t_ll, &cap)) return NULL;
    if (check_cell(e, s_ll, "start") < 0 || check_cell(e, t_ll, "goal") < 0) return NULL;
    int32_t s = (int32_t)s_ll, t = (int32_t)t_ll;
    if (++e->stamp == 0) { /* wrapped: clear the marks */
        memset(e->seen, 0, (size_t)e->n * sizeof(uint32_t));
        e->stamp = 1;
    }
    uint32_t stamp = e->stamp;
    Py_ssize_t len = 0, cap_len = 256;
    int32_t *path = (int32_t *)malloc((size_t)cap_len * sizeof(int32_t));
    if (path == NULL) return PyErr_NoMemory();
    path[len++] = s;
    e->seen[s] = stamp;
    int64_t cost = 0;
    int32_t u = s, prev_step = 0, vs[8];
    int64_t cs[8];
    int status = 0;
    int32_t stuck_at = -1;
    while (u != t) {
        if (len >= cap) {
            status = 1;
            break;
        }
        int32_t want = u + prev_step;
        int k = edges(e, u, vs, cs);
        int64_t best = INF_COST, best_c = 0;
        int32_t best_v = -1;
        for (int j = 0; j < k; j++) {
            int64_t total = cs[j] + e->g[vs[j]];
            if (total < best) {
                best = total;
                best_v = vs[j];
                best_c = cs[j];
            } else if (total == best && vs[j] == want) {
                best_v = vs[j];
                best_c = cs[j];
            }
        }
        if (best_v < 0 || e->seen[best_v] == stamp) {
            status = 2;
            stuck_at = u;
            break;
        }
        prev_step = best_v - u;
        cost += best_c;
        u = best_v;
        if (len == cap_len) {
            cap_len *= 2;
            int32_t *grown = (int32_t *)realloc(path, (size_t)cap_len * sizeof(int32_t));
            if (grown == NULL) {
                free(path);
                return PyErr_NoMemory();
            }
            path = grown;
        }
        path[len++] = u;
        e->seen[u] = stamp;
    }
    PyObject *cells = PyList_New(status == 0 ? len : 0);
    if (cells == NULL) {
        free(path);
        return NULL;
    }
    if (status == 0) {
        for (Py_ssize_t i = 0; i < len; i++) {
            PyObject *cell = Py_BuildValue("(ii)", path[i] / e->w, path[i] % e->w);
            if (cell == NULL) {
                free(path);
                Py_DECREF(cells);
                return NULL;
            }
            PyList_SET_ITEM(cells, i, cell);
        }
    }
    free(path);
    return Py_BuildValue("(iNLi)", status, cells, (long long)cost, stuck_at);
}

/* g(i), rhs(i): one cell's values (for tests). */
static PyObject *Engine_g(Engine *e, PyObject *arg) {
    long long i = PyLong_AsLongLong(arg);
    if ((i == -1 && PyErr_Occurred()) || check_cell(e, i, "") < 0) return NULL;
    return PyLong_FromLongLong(e->g[i]);
}

static PyObject *Engine_rhs(Engine *e, PyObject *arg) {
    long long i = PyLong_AsLongLong(arg);
    if ((i == -1 && PyErr_Occurred()) || check_cell(e, i, "") < 0) return NULL;
    return PyLong_FromLongLong(e->rhs[i]);
}

static PyObject *Engine_get_km(Engine *e, void *closure) {
    (void)closure;
    return PyLong_FromLongLong(e->km);
}

static PyMethodDef Engine_methods[] = {
    {"set_trav", (PyCFunction)Engine_set_trav, METH_O, "Copy the traversability mask."},
    {"set_pen", (PyCFunction)Engine_set_pen, METH_O, "Copy the cells' cost penalties."},
    {"initialise", (PyCFunction)Engine_initialise, METH_VARARGS, "New search (start, goal)."},
    {"move_start", (PyCFunction)Engine_move_start, METH_VARARGS, "k_m += h(last, start)."},
    {"apply_pending", (PyCFunction)Engine_apply_pending, METH_VARARGS,
     "Recompute rhs of cells whose edges changed (cells, start)."},
    {"compute", (PyCFunction)Engine_compute, METH_O, "ComputeShortestPath(start) -> expansions."},
    {"extract", (PyCFunction)Engine_extract, METH_VARARGS,
     "Greedy path (start, goal, cap) -> (status, cells, cost, stuck_at)."},
    {"g", (PyCFunction)Engine_g, METH_O, "g of a flat cell."},
    {"rhs", (PyCFunction)Engine_rhs, METH_O, "rhs of a flat cell."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Engine_getset[] = {
    {"km", (getter)Engine_get_km, NULL, "the key modifier k_m", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject EngineType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "robot_core.planning._dstar_core.Engine",
    .tp_basicsize = sizeof(Engine),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "D* Lite search state on one planning map (height, width, cost_weight).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Engine_init,
    .tp_dealloc = (destructor)Engine_dealloc,
    .tp_methods = Engine_methods,
    .tp_getset = Engine_getset,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_dstar_core", "D* Lite's hot loop in C (see dstar_lite.py).", -1,
    NULL, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__dstar_core(void) {
    if (PyType_Ready(&EngineType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&EngineType);
    if (PyModule_AddObject(m, "Engine", (PyObject *)&EngineType) < 0) {
        Py_DECREF(&EngineType);
        Py_DECREF(m);
        return NULL;
    }
    if (PyModule_AddIntConstant(m, "INF", (long)INF_COST) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
