"""The SVMs behind every learned behaviour and what surrounds them (section 5.3.2): the linear SVM
(standardisation and liblinear) and the one with a Gaussian kernel (libsvm), their checked
settings, the thresholds tau of ReliefF's weights, and Platt's sigmoid that calibrates their
decisions into probabilities."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from afford import thesis

#: The largest share of the features a behaviour's model keeps: the thesis's (thesis.MAX_SHARE).
#: The tau grid stops there, which also bounds the cost of the fits that choose tau.
MAX_SHARE = thesis.MAX_SHARE

#: Stopping tolerance of liblinear's and libsvm's SVMs that only score a candidate on a fold (the
#: L1 and kernel candidates; LinearSVC's default, 1e-4, for the final model): their accuracies pick
#: the hyper-parameters, and a tenth of the precision halves their time while leaving the
#: accuracies as they were (a checked fold: the same to 0.25 points at 214, 548 and 900 features).
#: The L2 candidates are solved exactly instead (squared_hinge_svm).
SELECTION_TOL = 1e-3

#: The linear SVM's penalties.
PENALTIES = ("l2", "l1")

#: The SVM's kernels: the thesis's linear SVM, or a Gaussian (RBF) kernel.
KERNELS = ("linear", "rbf")


#: The SVMs' C, linear or kernel, lies in [MIN_C, MAX_C]: beyond it an SVM barely regularises and
#: liblinear and libsvm iterate for as long as they take (C = 1e308 ran for over ten minutes); the
#: searches' grids lie well inside (afford.learning.search.DEFAULT_CS, RBFGrid).
MIN_C, MAX_C = 1e-6, 1e4


def check_svm(C: Any, penalty: Any) -> None:
    """Raises ValueError naming a penalty other than PENALTIES or a C outside [MIN_C, MAX_C]."""
    if penalty not in PENALTIES:
        raise ValueError(f"penalty must be one of {PENALTIES}, got {penalty!r}")
    check_C(C)


def check_svm_grid(Cs: Any, penalties: Any) -> None:
    """Raises ValueError unless Cs and penalties each name at least one value and every pair passes
    check_svm (a C of 1e308 would run liblinear without end: checked before any data is read)."""
    if not Cs or not penalties:
        raise ValueError("Cs and penalties must name at least one value each")
    for C in Cs:
        for penalty in penalties:
            check_svm(C, penalty)


def check_C(C: Any) -> None:
    """Raises ValueError unless C is a number in [MIN_C, MAX_C]."""
    if not (isinstance(C, (int, float, np.integer, np.floating)) and not isinstance(C, bool) and np.isfinite(C)
            and MIN_C <= C <= MAX_C):
        raise ValueError(f"C must be a number in [{MIN_C:g}, {MAX_C:g}], got {C!r}")


def linear_svm(C: float = 1.0, penalty: str = "l2", tol: float = 1e-4, seed: int = 0) -> Any:
    """Standardisation and a linear SVM (squared hinge loss; L1 or L2 penalty), as one pipeline.
    L1 is solved in the primal (liblinear's coordinate descent), L2 in whichever of primal and
    dual is cheaper for the data's shape."""
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import LinearSVC

    check_svm(C, penalty)
    dual: Any = False if penalty == "l1" else "auto"
    return make_pipeline(StandardScaler(), LinearSVC(C=float(C), penalty=penalty, dual=dual, tol=tol, max_iter=20000,
                                                     random_state=seed))


#: Above this many features (with the bias), the search's L2 fits fall back to liblinear: Newton's
#: method factors a (features x features) matrix at every step.
NEWTON_MAX_FEATURES = 2048


def squared_hinge_svm(Z: npt.NDArray[np.float64], y: npt.NDArray[np.float64], C: float,
                      w: npt.NDArray[np.float64] | None = None, gram: npt.NDArray[np.float64] | None = None,
                      max_iter: int = 100) -> npt.NDArray[np.float64]:
    """The weights w minimising 0.5 |w|^2 + C sum_i max(0, 1 - y_i w . z_i)^2: the problem liblinear
    solves for LinearSVC's L2 penalty and squared hinge loss, whose bias is a last column of ones
    in Z, penalised as the weights (intercept_scaling 1). Solved to its optimum by the finite
    Newton method (Keerthi and DeCoste 2005): on the trials inside the margin the objective is a
    quadratic, whose minimiser is the step, with a backtracking line search; it ends when a full
    step leaves the trials inside the margin as they were (the quadratic's minimiser is then the
    objective's). The search's decisions agree with liblinear run to tol 1e-10 to about 1e-7
    (liblinear at the search's old tol 1e-3: to about 1e-2), in a fraction of its time.

    y holds +-1; ``w`` starts the iteration (e.g. the solution at a smaller C); ``gram`` is Z' Z,
    when the caller shares it between fits."""
    from scipy import linalg as scipy_linalg

    n, d = Z.shape
    w = np.zeros(d) if w is None else np.array(w, dtype=np.float64)
    o = Z @ w
    inside = 1.0 - y * o > 0

    def inner(rows: npt.NDArray[np.bool_]) -> npt.NDArray[np.float64]:
        # Z_I' Z_I of the trials inside the margin, from whichever of them and the rest are fewer.
        if rows.sum() <= n // 2:
            return np.asarray(Z[rows].T @ Z[rows])
        out = np.asarray(Z[~rows].T @ Z[~rows])
        return np.asarray((Z.T @ Z if gram is None else gram) - out)

    H_I = inner(inside)
    for _ in range(max_iter):
        m = 1.0 - y * o
        g = w - 2.0 * C * (Z.T @ np.where(inside, y * m, 0.0))
        H = 2.0 * C * H_I
        H.flat[::d + 1] += 1.0
        step = scipy_linalg.cho_solve(scipy_linalg.cho_factor(H, check_finite=False), -g, check_finite=False)
        Zs = Z @ step
        f0, slope, t = _squared_hinge_objective(w, o, y, C), float(g @ step), 1.0
        if -slope <= 1e-14 * max(1.0, f0):
            break  # at the optimum already
        while _squared_hinge_objective(w + t * step, o + t * Zs, y, C) > f0 + 1e-4 * t * slope and t > 1e-12:
            t *= 0.5
        w, o = w + t * step, o + t * Zs
        now = 1.0 - y * o > 0
        entered, left = now & ~inside, inside & ~now
        if t == 1.0 and not entered.any() and not left.any():
            break  # the quadratic's minimiser, with the same trials inside: the optimum
        if entered.sum() + left.sum() < min(now.sum(), n - now.sum()):
            H_I = H_I + Z[entered].T @ Z[entered] - Z[left].T @ Z[left]
        else:
            H_I = inner(now)
        inside = now
    return w


def _squared_hinge_objective(w: npt.NDArray[np.float64], o: npt.NDArray[np.float64], y: npt.NDArray[np.float64],
                             C: float) -> float:
    """squared_hinge_svm's objective at weights w, whose decisions on the trials are o."""
    return float(0.5 * w @ w + C * np.sum(np.maximum(0.0, 1.0 - y * o) ** 2))


def svm_parts(model: Any) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], float]:
    """A fitted linear_svm pipeline as (mean, scale, coef, intercept): its standardisation, and
    the SVM on the standardised features."""
    scaler, svm = model.steps[0][1], model.steps[1][1]
    return (np.asarray(scaler.mean_, dtype=np.float64), np.asarray(scaler.scale_, dtype=np.float64),
            np.asarray(svm.coef_[0], dtype=np.float64), float(svm.intercept_[0]))


def squared_distances(A: npt.NDArray[np.float64], B: npt.NDArray[np.float64],
                      B_norms: npt.NDArray[np.float64] | None = None,
                      out: npt.NDArray[np.float64] | None = None) -> npt.NDArray[np.float64]:
    """|a_i - b_j|^2 of every row of A (n, d) and of B (m, d), as (n, m); never negative.
    ``B_norms``: the rows' |b_j|^2, when the caller keeps them (a model's support vectors);
    ``out``: an (n, m) float64 array to write them into (no other (n, m) array is made)."""
    b2 = (B * B).sum(axis=1) if B_norms is None else B_norms
    d2 = np.matmul(A, B.T, out=out)
    d2 *= -2.0
    d2 += (A * A).sum(axis=1)[:, None]
    d2 += b2[None, :]
    return np.asarray(np.maximum(d2, 0.0, out=d2))


def rbf_kernel(A: npt.NDArray[np.float64], B: npt.NDArray[np.float64], gamma: float,
               B_norms: npt.NDArray[np.float64] | None = None) -> npt.NDArray[np.float64]:
    """exp(-gamma |a_i - b_j|^2), (n, m): the RBF kernel scikit-learn's SVC(kernel="rbf") uses."""
    return np.asarray(np.exp(-gamma * squared_distances(A, B, B_norms)))


#: Up to this many training rows (trials, and their mirror images), the RBF SVMs are fitted on a
#: precomputed kernel matrix (rows^2 doubles, written in place: 2.1 GB at 16,384), which BLAS
#: computes and libsvm then fits several times faster than computing each kernel value itself
#: (16,000 rows of 386 features, one thread of an AMD EPYC: 8-12 s instead of 32); above, on the
#: features (the matrix would take 4.6 GB per fit at 24,000 rows).
PRECOMPUTED_ROWS = 16_384


def standardisation(Z: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """StandardScaler's mean and scale of the columns of Z (a constant column scales by 1)."""
    from sklearn.preprocessing import StandardScaler

    scaler = StandardScaler().fit(Z)
    return np.asarray(scaler.mean_, dtype=np.float64), np.asarray(scaler.scale_, dtype=np.float64)


def fit_rbf_svm(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], C: float, gamma_scale: float
                      ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float, npt.NDArray[np.float64],
                                 npt.NDArray[np.float64], float]:
    """The RBF SVM on all of A (standardised): (mean, scale, gamma, support vectors, dual
    coefficients, intercept), its decision being dual @ exp(-gamma |z - support|^2) + intercept;
    above EXACT_RBF_ROWS rows, Nystroem's approximation of it (fit_nystroem_svm)."""
    from sklearn.svm import SVC

    if len(A) > EXACT_RBF_ROWS:
        return fit_nystroem_svm(A, y, C, gamma_scale)

    Z = np.asarray(A, dtype=np.float64)
    mean, scale = standardisation(Z)
    Z = (Z - mean) / scale
    gamma = gamma_scale / Z.shape[1]
    if Z.shape[0] <= PRECOMPUTED_ROWS:
        K = squared_distances(Z, Z, out=np.empty((Z.shape[0], Z.shape[0])))  # the one (rows x rows) array
        K *= -gamma
        model = SVC(C=C, kernel="precomputed").fit(np.exp(K, out=K), y)
        del K
        support = Z[model.support_]
    else:
        model = SVC(C=C, kernel="rbf", gamma=gamma, cache_size=1000).fit(Z, y)
        support = np.asarray(model.support_vectors_, dtype=np.float64)
    return (mean, scale, gamma, np.ascontiguousarray(support), np.asarray(model.dual_coef_[0], dtype=np.float64),
            float(model.intercept_[0]))


#: Above this many training rows (trials and their mirror images) the RBF SVM's final fit is
#: Nystroem's approximation (fit_nystroem_svm) instead of libsvm's exact one, whose time grows
#: with the square of the rows and more (96,000 rows: hours per behaviour).
EXACT_RBF_ROWS = 24_000

#: The Nystroem approximation's components: training rows drawn at random, the kernel's basis.
#: A decision costs one kernel value per component (as one per support vector of the exact SVM,
#: which has 4,000 to 5,000 at 16,000 rows). Measured at 8,000 training trials of the seed-7050
#: store (16,000 rows with mirror images, the same search's choices), 1,000 and 2,000 components
#: came within about a point of the exact fit, neither better on every behaviour; at 96,000 rows a
#: fit holds the features (8 bytes a value) and liblinear's copy of them (16): 2.3 GB at 1,000.
NYSTROEM_COMPONENTS = 1000


def kernel_fit(kernel: str, rows: int) -> str | None:
    """How fit_rbf_svm fits a kernel SVM's final model on this many rows: "exact" (libsvm) or
    "nystroem" (above EXACT_RBF_ROWS); None for the linear SVM."""
    return None if kernel == "linear" else "nystroem" if rows > EXACT_RBF_ROWS else "exact"


def fit_nystroem_svm(A: npt.NDArray[Any], y: npt.NDArray[np.bool_], C: float, gamma_scale: float,
                     components: int = NYSTROEM_COMPONENTS, seed: int = 0, loss: str = "squared_hinge"
                     ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float, npt.NDArray[np.float64],
                                npt.NDArray[np.float64], float]:
    """The RBF SVM on all of A (standardised) through Nystroem's approximation of its kernel:
    ``components`` rows B drawn at random, the features phi(z) = k(z, B) K_BB^(-1/2) (K_BB's
    pseudo-inverse square root, as scikit-learn's Nystroem), and a linear SVM (hinge loss, the
    same C) on them. Its decision w . phi(z) + b is k(z, B) (K_BB^(-1/2) w) + b: returned as
    fit_rbf_svm's parts, with B as the support vectors and K_BB^(-1/2) w as the dual
    coefficients, so a model stores and decides as an exact one does."""
    from sklearn.svm import LinearSVC

    Z = np.asarray(A, dtype=np.float64)
    mean, scale = standardisation(Z)
    Z = (Z - mean) / scale
    gamma = gamma_scale / Z.shape[1]
    rng = np.random.default_rng(seed)
    B = Z[np.sort(rng.choice(Z.shape[0], size=min(int(components), Z.shape[0]), replace=False))]
    U, S, Vt = np.linalg.svd(rbf_kernel(B, B, gamma))
    root = (U / np.sqrt(np.maximum(S, 1e-12))) @ Vt  # K_BB^(-1/2), symmetric
    b2 = (B * B).sum(axis=1)
    Phi = np.empty((Z.shape[0], B.shape[0]), dtype=np.float64)
    for a in range(0, Z.shape[0], 4096):  # in blocks: one block's kernel values at a time
        Phi[a:a + 4096] = rbf_kernel(Z[a:a + 4096], B, gamma, b2) @ root
    svm = LinearSVC(C=float(C), loss=loss, dual=False, intercept_scaling=10.0, tol=1e-4, max_iter=1000,
                    random_state=seed).fit(Phi, y)
    dual = root @ np.asarray(svm.coef_[0], dtype=np.float64)
    return mean, scale, gamma, np.ascontiguousarray(B), dual, float(svm.intercept_[0])


def default_taus(weights: npt.NDArray[np.float64], count: int = 12, max_features: int | None = None
                 ) -> npt.NDArray[np.float64]:
    """Thresholds from keeping the top ~5 features to the top 10% of those with positive weight,
    and to no more than max_features of them; descending (the fewest features first)."""
    positive = np.sort(weights[weights > 0])[::-1]
    if positive.size == 0:
        return np.array([float(np.max(weights))])
    top = max(1, positive.size // 10 or positive.size)
    if max_features is not None:
        top = max(1, min(top, int(max_features)))
    keep = np.unique(np.geomspace(min(5, top), top, count).round().astype(int))
    return np.asarray([positive[min(k, positive.size) - 1] for k in keep], dtype=np.float64)


def kept(weights: npt.NDArray[np.float64], tau: float) -> npt.NDArray[np.intp]:
    """The features of weight >= tau; the best one alone when none is."""
    keep = np.flatnonzero(weights >= tau)
    return keep if keep.size else np.array([int(np.argmax(weights))])


def platt_scaling(decision: npt.ArrayLike, y: npt.ArrayLike) -> tuple[float, float]:
    """Platt's sigmoid P(y = 1 | f) = 1 / (1 + exp(a f + b)) fitted to decision values f of
    held-out data (Platt 1999, with its smoothed targets (N+ + 1) / (N+ + 2) and 1 / (N- + 2), so
    that separable data does not give an infinite slope)."""
    from scipy.optimize import minimize

    f = np.asarray(decision, dtype=np.float64).ravel()
    t = np.asarray(y, dtype=bool).ravel()
    pos, neg = int(t.sum()), int((~t).sum())
    target = np.where(t, (pos + 1.0) / (pos + 2.0), 1.0 / (neg + 2.0))

    def loss(p: npt.NDArray[np.float64]) -> tuple[float, npt.NDArray[np.float64]]:
        # The cross-entropy of the targets with q = 1 / (1 + exp(z)): -log q = log(1 + exp(z)),
        # -log(1 - q) = log(1 + exp(z)) - z, written stably; its derivative in z is target - q.
        z = p[0] * f + p[1]
        log1pexp = np.logaddexp(0.0, z)
        value = float(np.sum(target * log1pexp + (1.0 - target) * (log1pexp - z)))
        g = target - 1.0 / (1.0 + np.exp(np.clip(z, -500, 500)))
        return value, np.array([float(np.sum(g * f)), float(np.sum(g))])

    start = np.array([0.0, float(np.log((neg + 1.0) / (pos + 1.0)))])
    res = minimize(loss, start, jac=True, method="BFGS")
    return float(res.x[0]), float(res.x[1])


def sigmoid_probability(decision: npt.ArrayLike, a: float, b: float) -> npt.NDArray[np.float64]:
    """P(afforded) of decision values under Platt's sigmoid (a, b)."""
    z = a * np.asarray(decision, dtype=np.float64) + b
    return np.asarray(1.0 / (1.0 + np.exp(np.clip(z, -500, 500))))
