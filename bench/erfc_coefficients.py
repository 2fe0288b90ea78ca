"""The Chebyshev coefficients of runtime/eval/src/batch/erfc.rs, computed with mpmath at 50 digits.

f(a) = (a + 1) exp(a^2) erfc(a) on [0, 28], in t = (a - 4) / (a + 4) rescaled from [-1, 0.75] to
u in [-1, 1] (u = (9a - 28) / (7a + 28)); the coefficients are the discrete Chebyshev transform at 80
Chebyshev nodes, 26 kept (the last ones are below 1e-18). Prints the interval and the coefficients as
f64 literals. Run: python3 bench/erfc_coefficients.py (needs mpmath).
"""
import mpmath as mp
mp.mp.dps = 50
A_MAX = mp.mpf(28); K = mp.mpf(4); N = 26
def f(a): return (a+1)*mp.erfc(a)*mp.exp(a*a)
t0 = (0-K)/(0+K); t1 = (A_MAX-K)/(A_MAX+K)
def g(u):
    t = (t1-t0)/2*u + (t1+t0)/2
    a = K*(1+t)/(1-t)
    return f(a)
M = 80
nodes = [mp.cos(mp.pi*(k+mp.mpf(1)/2)/M) for k in range(M)]
vals = [g(u) for u in nodes]
c = []
for j in range(N):
    s = mp.fsum(vals[k]*mp.cos(mp.pi*j*(k+mp.mpf(1)/2)/M) for k in range(M))
    c.append(2*s/M)
c[0] /= 2
print("t0", t0, "t1", t1)
print("mid", mp.nstr((t1+t0)/2, 20), "half", mp.nstr((t1-t0)/2,20))
for x in c: print("    %s," % repr(float(x)))
