/* DOP853: Dormand and Prince's explicit Runge-Kutta pair of order 8 with
 * the 5th/3rd-order error estimate and the 7th-order dense output, as in
 * Hairer, Norsett and Wanner, "Solving ODEs I", section II.10 (Hairer's
 * coefficients; the step-size rule with safety 0.9 and growth in
 * [1/3, 6] is the book's). emgyro/dop853.h. */
#include <math.h>
#include <stddef.h>
#include <string.h>
#include "emgyro/emgyro.h"

/* The Dormand-Prince coefficient tables keep their hand layout (rows by stage). */
/* clang-format off */
/* nodes c_i */
static const double C[16] = {
    0.0, 0.526001519587677318785587544488e-01, 0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510, 0.281649658092772603273242802490, 0.333333333333333333333333333333, 0.25,
    0.307692307692307692307692307692, 0.651282051282051282051282051282, 0.6, 0.857142857142857142857142857142,
    1.0, 1.0, 0.1, 0.2, 0.777777777777777777777777777778};
/* a_ij (stage i from stages j < i); row 12 is b, rows 13-15 the dense-output stages */
static const double A[16][16] = {
    [1] = {
        [0] = 5.26001519587677318785587544488e-2},
    [2] = {
        [0] = 1.97250569845378994544595329183e-2, [1] = 5.91751709536136983633785987549e-2},
    [3] = {
        [0] = 2.95875854768068491816892993775e-2, [2] = 8.87627564304205475450678981324e-2},
    [4] = {
        [0] = 2.41365134159266685502369798665e-1, [2] = -8.84549479328286085344864962717e-1,
        [3] = 9.24834003261792003115737966543e-1},
    [5] = {
        [0] = 3.7037037037037037037037037037e-2, [3] = 1.70828608729473871279604482173e-1,
        [4] = 1.25467687566822425016691814123e-1},
    [6] = {
        [0] = 3.7109375e-2, [3] = 1.70252211019544039314978060272e-1, [4] = 6.02165389804559606850219397283e-2,
        [5] = -1.7578125e-2},
    [7] = {
        [0] = 3.70920001185047927108779319836e-2, [3] = 1.70383925712239993810214054705e-1,
        [4] = 1.07262030446373284651809199168e-1, [5] = -1.53194377486244017527936158236e-2,
        [6] = 8.27378916381402288758473766002e-3},
    [8] = {
        [0] = 6.24110958716075717114429577812e-1, [3] = -3.36089262944694129406857109825,
        [4] = -8.68219346841726006818189891453e-1, [5] = 2.75920996994467083049415600797e1,
        [6] = 2.01540675504778934086186788979e1, [7] = -4.34898841810699588477366255144e1},
    [9] = {
        [0] = 4.77662536438264365890433908527e-1, [3] = -2.48811461997166764192642586468,
        [4] = -5.90290826836842996371446475743e-1, [5] = 2.12300514481811942347288949897e1,
        [6] = 1.52792336328824235832596922938e1, [7] = -3.32882109689848629194453265587e1,
        [8] = -2.03312017085086261358222928593e-2},
    [10] = {
        [0] = -9.3714243008598732571704021658e-1, [3] = 5.18637242884406370830023853209,
        [4] = 1.09143734899672957818500254654, [5] = -8.14978701074692612513997267357,
        [6] = -1.85200656599969598641566180701e1, [7] = 2.27394870993505042818970056734e1,
        [8] = 2.49360555267965238987089396762, [9] = -3.0467644718982195003823669022},
    [11] = {
        [0] = 2.27331014751653820792359768449, [3] = -1.05344954667372501984066689879e1,
        [4] = -2.00087205822486249909675718444, [5] = -1.79589318631187989172765950534e1,
        [6] = 2.79488845294199600508499808837e1, [7] = -2.85899827713502369474065508674,
        [8] = -8.87285693353062954433549289258, [9] = 1.23605671757943030647266201528e1,
        [10] = 6.43392746015763530355970484046e-1},
    [12] = {
        [0] = 5.42937341165687622380535766363e-2, [5] = 4.45031289275240888144113950566,
        [6] = 1.89151789931450038304281599044, [7] = -5.8012039600105847814672114227,
        [8] = 3.1116436695781989440891606237e-1, [9] = -1.52160949662516078556178806805e-1,
        [10] = 2.01365400804030348374776537501e-1, [11] = 4.47106157277725905176885569043e-2},
    [13] = {
        [0] = 5.61675022830479523392909219681e-2, [6] = 2.53500210216624811088794765333e-1,
        [7] = -2.46239037470802489917441475441e-1, [8] = -1.24191423263816360469010140626e-1,
        [9] = 1.5329179827876569731206322685e-1, [10] = 8.20105229563468988491666602057e-3,
        [11] = 7.56789766054569976138603589584e-3, [12] = -8.298e-3},
    [14] = {
        [0] = 3.18346481635021405060768473261e-2, [5] = 2.83009096723667755288322961402e-2,
        [6] = 5.35419883074385676223797384372e-2, [7] = -5.49237485713909884646569340306e-2,
        [10] = -1.08347328697249322858509316994e-4, [11] = 3.82571090835658412954920192323e-4,
        [12] = -3.40465008687404560802977114492e-4, [13] = 1.41312443674632500278074618366e-1},
    [15] = {
        [0] = -4.28896301583791923408573538692e-1, [5] = -4.69762141536116384314449447206,
        [6] = 7.68342119606259904184240953878, [7] = 4.06898981839711007970213554331,
        [8] = 3.56727187455281109270669543021e-1, [12] = -1.39902416515901462129418009734e-3,
        [13] = 2.9475147891527723389556272149, [14] = -9.15095847217987001081870187138},
};
/* the 3rd-order weights differ from b at three stages: E3_j = b_j - bhh_j there, b_j elsewhere */
static const int BHH_STAGE[3] = {0, 8, 11};
static const double BHH[3] = {
    0.244094488188976377952755905512, 0.733846688281611857341361741547, 0.220588235294117647058823529412e-1};
/* the 5th-order error weights */
static const double E5[12] = {
    [0] = 0.1312004499419488073250102996e-1, [5] = -0.1225156446376204440720569753e1,
    [6] = -0.4957589496572501915214079952, [7] = 0.1664377182454986536961530415e1,
    [8] = -0.3503288487499736816886487290, [9] = 0.3341791187130174790297318841,
    [10] = 0.8192320648511571246570742613e-1, [11] = -0.2235530786388629525884427845e-1};
/* dense output: the 4 highest coefficients of the 7th-order interpolant */
static const double D[4][16] = {
    [0] = {
        [0] = -0.84289382761090128651353491142e1, [5] = 0.56671495351937776962531783590,
        [6] = -0.30689499459498916912797304727e1, [7] = 0.23846676565120698287728149680e1,
        [8] = 0.21170345824450282767155149946e1, [9] = -0.87139158377797299206789907490,
        [10] = 0.22404374302607882758541771650e1, [11] = 0.63157877876946881815570249290,
        [12] = -0.88990336451333310820698117400e-1, [13] = 0.18148505520854727256656404962e2,
        [14] = -0.91946323924783554000451984436e1, [15] = -0.44360363875948939664310572000e1},
    [1] = {
        [0] = 0.10427508642579134603413151009e2, [5] = 0.24228349177525818288430175319e3,
        [6] = 0.16520045171727028198505394887e3, [7] = -0.37454675472269020279518312152e3,
        [8] = -0.22113666853125306036270938578e2, [9] = 0.77334326684722638389603898808e1,
        [10] = -0.30674084731089398182061213626e2, [11] = -0.93321305264302278729567221706e1,
        [12] = 0.15697238121770843886131091075e2, [13] = -0.31139403219565177677282850411e2,
        [14] = -0.93529243588444783865713862664e1, [15] = 0.35816841486394083752465898540e2},
    [2] = {
        [0] = 0.19985053242002433820987653617e2, [5] = -0.38703730874935176555105901742e3,
        [6] = -0.18917813819516756882830838328e3, [7] = 0.52780815920542364900561016686e3,
        [8] = -0.11573902539959630126141871134e2, [9] = 0.68812326946963000169666922661e1,
        [10] = -0.10006050966910838403183860980e1, [11] = 0.77771377980534432092869265740,
        [12] = -0.27782057523535084065932004339e1, [13] = -0.60196695231264120758267380846e2,
        [14] = 0.84320405506677161018159903784e2, [15] = 0.11992291136182789328035130030e2},
    [3] = {
        [0] = -0.25693933462703749003312586129e2, [5] = -0.15418974869023643374053993627e3,
        [6] = -0.23152937917604549567536039109e3, [7] = 0.35763911791061412378285349910e3,
        [8] = 0.93405324183624310003907691704e2, [9] = -0.37458323136451633156875139351e2,
        [10] = 0.10409964950896230045147246184e3, [11] = 0.29840293426660503123344363579e2,
        [12] = -0.43533456590011143754432175058e2, [13] = 0.96324553959188282948394950600e2,
        [14] = -0.39177261675615439165231486172e2, [15] = -0.14972683625798562581422125276e3},
};
/* clang-format on */

emg_dop853_options emg_dop853_options_default(void)
{
    emg_dop853_options o;
    o.rtol = 1e-12;
    o.atol = 1e-12;
    o.h_initial = 0.0;
    o.h_max = 0.0;
    o.h_fixed = 0.0;
    o.max_steps = 100000000L;
    return o;
}

/* y = (q[4], w_body[3]) for the fixed-point model, (x[3], v[3], q[4], w_body[3]) for the free body. */
static void rhs(const emg_dop853 *ig, double t, const double *y, double *dy)
{
    if (!ig->free_body) {
        emg_state s;
        s.t = t;
        memcpy(s.q, y, sizeof s.q);
        memcpy(s.w_body, y + 4, sizeof s.w_body);
        emg_motion_rhs_quat(ig->model, &s, dy, dy + 4);
    } else {
        emg_free_state s;
        emg_free_rate r;
        s.t = t;
        memcpy(s.x_cm_world, y, sizeof s.x_cm_world);
        memcpy(s.v_cm_world, y + 3, sizeof s.v_cm_world);
        memcpy(s.q, y + 6, sizeof s.q);
        memcpy(s.w_body, y + 10, sizeof s.w_body);
        emg_free_rhs(ig->model, &s, &r);
        memcpy(dy, r.dx_world, sizeof r.dx_world);
        memcpy(dy + 3, r.dv_world, sizeof r.dv_world);
        memcpy(dy + 6, r.dq, sizeof r.dq);
        memcpy(dy + 10, r.dw_body, sizeof r.dw_body);
    }
}

static int all_finite(const double *y, int n)
{
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += y[i] * 0.0;
    return sum == 0.0; /* NaN or an infinity makes y * 0 a NaN */
}

static emg_status check_options(const emg_dop853_options *o, emg_error *err)
{
    if (!(o->rtol > 0.0) || !isfinite(o->rtol))
        return emg_fail(err, EMG_ERR_INVALID, "opts.rtol", "rtol = %g must be finite and > 0", o->rtol);
    if (!(o->atol > 0.0) || !isfinite(o->atol))
        return emg_fail(err, EMG_ERR_INVALID, "opts.atol", "atol = %g must be finite and > 0", o->atol);
    if (!(o->h_initial >= 0.0) || !isfinite(o->h_initial))
        return emg_fail(err, EMG_ERR_INVALID, "opts.h_initial",
                        "h_initial = %g s must be finite and >= 0 (0: automatic)", o->h_initial);
    if (!(o->h_max >= 0.0) || !isfinite(o->h_max))
        return emg_fail(err, EMG_ERR_INVALID, "opts.h_max", "h_max = %g s must be finite and >= 0 (0: no limit)",
                        o->h_max);
    if (!(o->h_fixed >= 0.0) || !isfinite(o->h_fixed))
        return emg_fail(err, EMG_ERR_INVALID, "opts.h_fixed", "h_fixed = %g s must be finite and >= 0 (0: adaptive)",
                        o->h_fixed);
    if (o->max_steps < 1)
        return emg_fail(err, EMG_ERR_INVALID, "opts.max_steps", "max_steps = %ld must be >= 1", o->max_steps);
    return EMG_OK;
}

/* Hairer's initial step: h ~ 0.01 |y| / |f|, then limited by the second derivative. */
static double initial_step(emg_dop853 *ig)
{
    const int n = ig->dim;
    const emg_dop853_options *o = &ig->opts;
    double dnf = 0.0, dny = 0.0, sk[EMG_DOP853_MAX_DIM];
    for (int i = 0; i < n; ++i) {
        sk[i] = o->atol + o->rtol * fabs(ig->y[i]);
        dnf += (ig->f[i] / sk[i]) * (ig->f[i] / sk[i]);
        dny += (ig->y[i] / sk[i]) * (ig->y[i] / sk[i]);
    }
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * sqrt(dny / dnf);
    if (o->h_max > 0.0) h = fmin(h, o->h_max);
    double y1[EMG_DOP853_MAX_DIM] = {0.0}, f1[EMG_DOP853_MAX_DIM];
    for (int i = 0; i < n; ++i) y1[i] = ig->y[i] + h * ig->f[i];
    rhs(ig, ig->t + h, y1, f1);
    ig->stats.rhs_evals++;
    double der2 = 0.0;
    for (int i = 0; i < n; ++i) der2 += ((f1[i] - ig->f[i]) / sk[i]) * ((f1[i] - ig->f[i]) / sk[i]);
    der2 = sqrt(der2) / h;
    double der12 = fmax(fabs(der2), sqrt(dnf));
    double h1 = der12 <= 1e-15 ? fmax(1e-6, h * 1e-3) : pow(0.01 / der12, 1.0 / 8.0);
    h = fmin(100.0 * h, h1);
    if (o->h_max > 0.0) h = fmin(h, o->h_max);
    return isfinite(h) && h > 0.0 ? h : 1e-6;
}

static emg_status start(emg_dop853 *ig, const emg_model *model, int free_body, const double *y0, double t0,
                        const emg_dop853_options *opts, emg_error *err)
{
    memset(ig, 0, sizeof *ig);
    ig->opts = opts ? *opts : emg_dop853_options_default();
    emg_status st = check_options(&ig->opts, err);
    if (st != EMG_OK) return st;
    ig->model = model;
    ig->free_body = free_body;
    ig->dim = free_body ? 13 : 7;
    memcpy(ig->y, y0, (size_t)ig->dim * sizeof *y0);
    if (!all_finite(ig->y, ig->dim) || !isfinite(t0))
        return emg_fail(err, EMG_ERR_INVALID, "state0", "the initial state (t = %g s) is not finite", t0);
    ig->t = ig->t_old = t0;
    rhs(ig, t0, ig->y, ig->f);
    ig->stats.rhs_evals = 1;
    if (!all_finite(ig->f, ig->dim))
        return emg_fail(err, EMG_ERR_NONFINITE, "state",
                        "the equations of motion are not finite at the initial state (t = %.17g s)", t0);
    ig->h = ig->opts.h_fixed > 0.0 ? ig->opts.h_fixed
        : ig->opts.h_initial > 0.0 ? ig->opts.h_initial
                                   : initial_step(ig);
    if (ig->opts.h_max > 0.0) ig->h = fmin(ig->h, ig->opts.h_max);
    emg_error_clear(err);
    return EMG_OK;
}

static void pack_state(const emg_state *s, double *y)
{
    memcpy(y, s->q, sizeof s->q);
    memcpy(y + 4, s->w_body, sizeof s->w_body);
}

static void pack_free(const emg_free_state *s, double *y)
{
    memcpy(y, s->x_cm_world, sizeof s->x_cm_world);
    memcpy(y + 3, s->v_cm_world, sizeof s->v_cm_world);
    memcpy(y + 6, s->q, sizeof s->q);
    memcpy(y + 10, s->w_body, sizeof s->w_body);
}

emg_status emg_dop853_init(emg_dop853 *ig, const emg_model *model, const emg_state *state0,
                           const emg_dop853_options *opts, emg_error *err)
{
    double y[EMG_DOP853_MAX_DIM];
    pack_state(state0, y);
    return start(ig, model, 0, y, state0->t, opts, err);
}

emg_status emg_dop853_init_free(emg_dop853 *ig, const emg_model *model, const emg_free_state *state0,
                                const emg_dop853_options *opts, emg_error *err)
{
    double y[EMG_DOP853_MAX_DIM];
    pack_free(state0, y);
    return start(ig, model, 1, y, state0->t, opts, err);
}

/* One trial step of size h from (t, y): the 12 stages, the new state y1
 * and f(t + h, y1) in k[12], and the error norm (Hairer's: the 5th-order
 * estimate, damped by the 3rd-order one). */
static double trial(emg_dop853 *ig, double h, double k[16][EMG_DOP853_MAX_DIM], double *y1)
{
    const int n = ig->dim;
    double ys[EMG_DOP853_MAX_DIM];
    memcpy(k[0], ig->f, (size_t)n * sizeof k[0][0]);
    for (int s = 1; s < 12; ++s) {
        for (int i = 0; i < n; ++i) {
            double acc = 0.0;
            for (int j = 0; j < s; ++j) acc += A[s][j] * k[j][i];
            ys[i] = ig->y[i] + h * acc;
        }
        rhs(ig, ig->t + C[s] * h, ys, k[s]);
    }
    double err5 = 0.0, err3 = 0.0;
    for (int i = 0; i < n; ++i) {
        double acc = 0.0, e5 = 0.0;
        for (int j = 0; j < 12; ++j) {
            acc += A[12][j] * k[j][i];
            e5 += E5[j] * k[j][i];
        }
        double e3 = acc - BHH[0] * k[BHH_STAGE[0]][i] - BHH[1] * k[BHH_STAGE[1]][i] - BHH[2] * k[BHH_STAGE[2]][i];
        y1[i] = ig->y[i] + h * acc;
        double sk = ig->opts.atol + ig->opts.rtol * fmax(fabs(ig->y[i]), fabs(y1[i]));
        err5 += (e5 / sk) * (e5 / sk);
        err3 += (e3 / sk) * (e3 / sk);
    }
    rhs(ig, ig->t + h, y1, k[12]);
    ig->stats.rhs_evals += 12;
    double deno = err5 + 0.01 * err3;
    if (!(deno > 0.0)) deno = 1.0;
    return fabs(h) * err5 * sqrt(1.0 / ((double)n * deno));
}

/* The dense output of the accepted step (t, y) -> (t + h, y1): three more stages and the 8 coefficients. */
static void make_dense(emg_dop853 *ig, double h, double k[16][EMG_DOP853_MAX_DIM], const double *y1)
{
    const int n = ig->dim;
    double ys[EMG_DOP853_MAX_DIM];
    for (int s = 13; s < 16; ++s) {
        for (int i = 0; i < n; ++i) {
            double acc = 0.0;
            for (int j = 0; j < s; ++j) acc += A[s][j] * k[j][i];
            ys[i] = ig->y[i] + h * acc;
        }
        rhs(ig, ig->t + C[s] * h, ys, k[s]);
    }
    ig->stats.rhs_evals += 3;
    for (int i = 0; i < n; ++i) {
        double dy = y1[i] - ig->y[i], bspl = h * k[0][i] - dy;
        ig->cont[0][i] = ig->y[i];
        ig->cont[1][i] = dy;
        ig->cont[2][i] = bspl;
        ig->cont[3][i] = dy - h * k[12][i] - bspl;
        for (int r = 0; r < 4; ++r) {
            double acc = 0.0;
            for (int j = 0; j < 16; ++j) acc += D[r][j] * k[j][i];
            ig->cont[4 + r][i] = h * acc;
        }
    }
}

emg_status emg_dop853_step(emg_dop853 *ig, double t_limit, emg_error *err)
{
    if (!isfinite(t_limit) || !(t_limit > ig->t))
        return emg_fail(err, EMG_ERR_INVALID, "t_limit", "t_limit = %.17g s must be finite and after t = %.17g s",
                        t_limit, ig->t);
    const int n = ig->dim;
    const int fixed = ig->opts.h_fixed > 0.0;
    double k[16][EMG_DOP853_MAX_DIM], y1[EMG_DOP853_MAX_DIM];
    int nonfinite_trials = 0;
    for (;;) {
        if (ig->stats.accepted + ig->stats.rejected >= ig->opts.max_steps)
            return emg_fail(err, EMG_ERR_REFUSED, "opts.max_steps",
                            "DOP853 used its %ld steps at t = %.17g s before reaching %.17g s (tolerances rtol = %g, "
                            "atol = %g)",
                            ig->opts.max_steps, ig->t, t_limit, ig->opts.rtol, ig->opts.atol);
        double h = fixed ? ig->opts.h_fixed : ig->h;
        int last = 0;
        if (ig->t + 1.01 * h >= t_limit) {
            h = t_limit - ig->t;
            last = 1;
        }
        if (!(h > 1e-14 * fmax(fabs(ig->t), fabs(t_limit))) && ig->h_nonfinite > 0.0)
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "DOP853: the equations of motion give a non-finite value just after t = %.17g s (every "
                            "trial step reaching past it, down to %g s, did)",
                            ig->t, ig->h_nonfinite);
        if (!(h > 1e-14 * fmax(fabs(ig->t), fabs(t_limit))))
            return emg_fail(err, EMG_ERR_REFUSED, "h",
                            "DOP853 step h = %g s at t = %.17g s is below what double precision resolves (tolerances "
                            "rtol = %g, atol = %g too tight for this problem?)",
                            h, ig->t, ig->opts.rtol, ig->opts.atol);
        double e = trial(ig, h, k, y1);
        if (!all_finite(y1, n) || !all_finite(k[12], n) || !isfinite(e)) {
            if (fixed)
                return emg_fail(err, EMG_ERR_NONFINITE, "state",
                                "DOP853 step from t = %.17g s with h = %g s gave a non-finite state", ig->t, h);
            /* an overflowing trial: retry much shorter, but not forever (the equations themselves
             * may be non-finite from here on) */
            if (++nonfinite_trials > 20)
                return emg_fail(err, EMG_ERR_NONFINITE, "state",
                                "DOP853: the equations of motion give a non-finite value after t = %.17g s, even "
                                "with a step of %g s",
                                ig->t, h);
            ig->h = 0.25 * h;
            ig->h_nonfinite = h;
            ig->stats.rejected++;
            ig->rejected_last = 1;
            continue;
        }
        /* the new step: h / fac, fac = e^(1/8) / 0.9 kept in [1/6, 3] (growth at most 6, shrink at most 3) */
        double fac = fmax(1.0 / 6.0, fmin(3.0, pow(e, 1.0 / 8.0) / 0.9));
        double h_new = h / fac;
        if (ig->opts.h_max > 0.0) h_new = fmin(h_new, ig->opts.h_max);
        if (!fixed && e > 1.0) {
            ig->h = h / fmin(3.0, pow(e, 1.0 / 8.0) / 0.9);
            ig->stats.rejected++;
            ig->rejected_last = 1;
            continue;
        }
        /* accepted */
        double scale = 0.0;
        for (int i = 0; i < n; ++i)
            scale = fmax(scale, ig->opts.atol + ig->opts.rtol * fmax(fabs(ig->y[i]), fabs(y1[i])));
        ig->stats.error_estimate += e * scale;
        make_dense(ig, h, k, y1);
        ig->t_old = ig->t;
        ig->t = last ? t_limit : ig->t + h;
        memcpy(ig->y, y1, (size_t)n * sizeof y1[0]);
        memcpy(ig->f, k[12], (size_t)n * sizeof y1[0]);
        ig->h_last = h;
        if (h >= ig->h_nonfinite) ig->h_nonfinite = 0.0;
        ig->stats.accepted++;
        ig->stats.h_min = ig->stats.accepted == 1 ? h : fmin(ig->stats.h_min, h);
        ig->stats.h_max = fmax(ig->stats.h_max, h);
        /* (a step shortened to land on t_limit keeps the planned step for what follows) */
        if (!last) ig->h = ig->rejected_last ? fmin(h_new, h) : h_new;
        ig->rejected_last = 0;
        emg_error_clear(err);
        return EMG_OK;
    }
}

/* y at time t in the last step from the dense output. */
static emg_status dense_at(const emg_dop853 *ig, double t, double *y, emg_error *err)
{
    if (!(ig->h_last > 0.0) || !(t >= ig->t_old && t <= ig->t))
        return emg_fail(err, EMG_ERR_INVALID, "t",
                        "t = %.17g s is outside the last DOP853 step [%.17g, %.17g] s (dense output is only inside it)",
                        t, ig->t_old, ig->t);
    const double s = (t - ig->t_old) / ig->h_last, s1 = 1.0 - s;
    for (int i = 0; i < ig->dim; ++i) {
        const double c4 = ig->cont[4][i] + s * (ig->cont[5][i] + s1 * (ig->cont[6][i] + s * ig->cont[7][i]));
        y[i] = ig->cont[0][i] + s * (ig->cont[1][i] + s1 * (ig->cont[2][i] + s * (ig->cont[3][i] + s1 * c4)));
    }
    return EMG_OK;
}

static void unpack_state(const double *y, double t, emg_state *out)
{
    out->t = t;
    memcpy(out->q, y, sizeof out->q);
    memcpy(out->w_body, y + 4, sizeof out->w_body);
    emg_quat_normalize(out->q);
}

static void unpack_free(const double *y, double t, emg_free_state *out)
{
    out->t = t;
    memcpy(out->x_cm_world, y, sizeof out->x_cm_world);
    memcpy(out->v_cm_world, y + 3, sizeof out->v_cm_world);
    memcpy(out->q, y + 6, sizeof out->q);
    memcpy(out->w_body, y + 10, sizeof out->w_body);
    emg_quat_normalize(out->q);
}

static emg_status want_kind(const emg_dop853 *ig, int free_body, emg_error *err)
{
    if (ig->free_body != free_body)
        return emg_fail(err, EMG_ERR_INVALID, "model", "this DOP853 integration is of the %s; use emg_dop853_%s",
                        ig->free_body ? "free body" : "fixed-point model",
                        ig->free_body ? "dense_free / current_free" : "dense / current");
    return EMG_OK;
}

emg_status emg_dop853_dense(const emg_dop853 *ig, double t, emg_state *out, emg_error *err)
{
    double y[EMG_DOP853_MAX_DIM];
    emg_status st = want_kind(ig, 0, err);
    if (st == EMG_OK) st = dense_at(ig, t, y, err);
    if (st != EMG_OK) return st;
    unpack_state(y, t, out);
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_dop853_dense_free(const emg_dop853 *ig, double t, emg_free_state *out, emg_error *err)
{
    double y[EMG_DOP853_MAX_DIM];
    emg_status st = want_kind(ig, 1, err);
    if (st == EMG_OK) st = dense_at(ig, t, y, err);
    if (st != EMG_OK) return st;
    unpack_free(y, t, out);
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_dop853_current(const emg_dop853 *ig, emg_state *out, emg_error *err)
{
    emg_status st = want_kind(ig, 0, err);
    if (st != EMG_OK) return st;
    unpack_state(ig->y, ig->t, out);
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_dop853_current_free(const emg_dop853 *ig, emg_free_state *out, emg_error *err)
{
    emg_status st = want_kind(ig, 1, err);
    if (st != EMG_OK) return st;
    unpack_free(ig->y, ig->t, out);
    emg_error_clear(err);
    return EMG_OK;
}

/* The sampling loop shared by both models: out is an array of emg_state or emg_free_state. */
static emg_status sample(emg_dop853 *ig, double t0, const double *t_samples, long n, void *out, emg_dop853_stats *stats,
                         emg_error *err)
{
    for (long i = 0; i < n; ++i)
        if (!isfinite(t_samples[i]) || t_samples[i] < (i ? t_samples[i - 1] : t0))
            return emg_fail(err, EMG_ERR_INVALID, "t_samples",
                            "t_samples[%ld] = %.17g s must be finite, >= the start %.17g s and >= the sample before", i,
                            t_samples[i], t0);
    emg_status st = EMG_OK;
    for (long i = 0; i < n && st == EMG_OK; ++i) {
        const double t = t_samples[i];
        while (st == EMG_OK && ig->t < t) st = emg_dop853_step(ig, n ? t_samples[n - 1] : t, err);
        if (st != EMG_OK) break;
        double y[EMG_DOP853_MAX_DIM];
        if (t == ig->t) memcpy(y, ig->y, sizeof y);
        else st = dense_at(ig, t, y, err);
        if (st != EMG_OK) break;
        if (ig->free_body) unpack_free(y, t, (emg_free_state *)out + i);
        else unpack_state(y, t, (emg_state *)out + i);
    }
    if (stats) *stats = ig->stats;
    if (st == EMG_OK) emg_error_clear(err);
    return st;
}

emg_status emg_dop853_sample(const emg_model *model, const emg_state *state0, const double *t_samples, long n,
                             emg_state *out, const emg_dop853_options *opts, emg_dop853_stats *stats, emg_error *err)
{
    emg_dop853 ig;
    emg_status st = emg_dop853_init(&ig, model, state0, opts, err);
    if (st != EMG_OK) return st;
    return sample(&ig, state0->t, t_samples, n, out, stats, err);
}

emg_status emg_dop853_sample_free(const emg_model *model, const emg_free_state *state0, const double *t_samples, long n,
                                  emg_free_state *out, const emg_dop853_options *opts, emg_dop853_stats *stats,
                                  emg_error *err)
{
    emg_dop853 ig;
    emg_status st = emg_dop853_init_free(&ig, model, state0, opts, err);
    if (st != EMG_OK) return st;
    return sample(&ig, state0->t, t_samples, n, out, stats, err);
}
