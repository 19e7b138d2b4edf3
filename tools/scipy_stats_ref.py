# Reference values for src/validate/stats.rs tests. Run: python3 tools/scipy_stats_ref.py
# Independent route: scipy.stats for t-tests / linregress / F; the repeated-measures ANOVA sums of
# squares come from an ordinary least-squares fit with subject and condition dummies (numpy lstsq),
# not from the marginal-means formula the Rust code uses.
import numpy as np, scipy
from scipy import stats
print("scipy", scipy.__version__)
opt = np.array([5.1, 6.3, 4.8, 7.2, 5.9, 6.6, 3.9, 8.1, 6.0, 5.5, 7.7, 4.4])
alg = np.array([6.0, 6.1, 5.9, 8.0, 6.4, 7.9, 4.2, 8.0, 7.1, 5.2, 8.8, 5.0])
t = stats.ttest_rel(alg, opt)
print("ttest_rel(alg, opt): t =", repr(t.statistic), "p =", repr(t.pvalue))
lr = stats.linregress(opt, alg)
print("linregress(opt, alg): slope", repr(lr.slope), "intercept", repr(lr.intercept), "r^2", repr(lr.rvalue**2))
d = alg - opt
print("bias", repr(d.mean()), "sd", repr(d.std(ddof=1)), "loa", repr(d.mean()-1.96*d.std(ddof=1)), repr(d.mean()+1.96*d.std(ddof=1)))
# subjects x conditions
Y = np.array([[5.0, -12.0, 30.0],[7.5, -20.0, 28.0],[4.0, -15.5, 35.0],[6.2, -18.0, 25.5],[8.0, -9.0, 40.0],[3.1, -22.0, 33.0]])
n, k = Y.shape
y = Y.reshape(-1)
subj = np.repeat(np.arange(n), k); cond = np.tile(np.arange(k), n)
def X_of(use_subj, use_cond):
    cols = [np.ones(n*k)]
    if use_subj: cols += [(subj == i).astype(float) for i in range(1, n)]
    if use_cond: cols += [(cond == j).astype(float) for j in range(1, k)]
    return np.column_stack(cols)
def sse(X):
    beta, *_ = np.linalg.lstsq(X, y, rcond=None); r = y - X @ beta; return r @ r
sse_full = sse(X_of(True, True)); sse_subj = sse(X_of(True, False))
ss_cond = sse_subj - sse_full
df1, df2 = k - 1, (k - 1) * (n - 1)
F = (ss_cond/df1) / (sse_full/df2)
print("rm-anova: F =", repr(F), "df", df1, df2, "p =", repr(stats.f.sf(F, df1, df2)), "ss_cond", repr(ss_cond), "ss_err", repr(sse_full))
# Greenhouse-Geisser epsilon via orthonormal contrasts
S = np.cov(Y, rowvar=False)
M = np.linalg.qr(np.column_stack([np.ones(k), np.eye(k)[:, :k-1]]))[0][:, 1:]
Sig = M.T @ S @ M
eps = np.trace(Sig)**2 / ((k-1) * np.trace(Sig @ Sig))
print("gg epsilon", repr(eps), "p_gg", repr(stats.f.sf(F, df1*eps, df2*eps)))
print("t.sf(2.1, 9)*2 =", repr(2*stats.t.sf(2.1, 9)))
