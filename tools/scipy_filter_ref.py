# Reference values for src/signal/filter.rs tests (scipy.signal). Run: python3 tools/scipy_filter_ref.py
import numpy as np, scipy
from scipy import signal
print("scipy", scipy.__version__)
b, a = signal.butter(4, 7.0, btype="low", fs=100.0)
print("b =", repr(b.tolist()))
print("a =", repr(a.tolist()))
print("zi =", repr(signal.lfilter_zi(b, a).tolist()))
n = 40
t = np.arange(n) / 100.0
x = np.sin(2*np.pi*3*t) + 0.5*np.sin(2*np.pi*20*t) + 0.1*t*t*100  # deterministic test signal
print("x[k] = sin(2π·3·t) + 0.5·sin(2π·20·t) + 10·t², t = k/100, k = 0..39")
y = signal.filtfilt(b, a, x)
print("filtfilt =", repr(y.tolist()))
b2, a2 = signal.butter(2, 5.0, btype="low", fs=60.0)
print("b2 =", repr(b2.tolist())); print("a2 =", repr(a2.tolist()))
x2 = x[:20]
print("filtfilt2 (order 2, 5 Hz, fs 60, x[:20]) =", repr(signal.filtfilt(b2, a2, x2).tolist()))
