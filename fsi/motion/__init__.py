"""Ground motion as engineers have it: recorded accelerograms, their processing, response
spectra and Eurocode 8 spectrum-compatible accelerograms.

- :mod:`fsi.motion.records`: readers of PEER NGA ``.AT2``, CSMIP/CESMD ``.V2`` and CSV files,
  and the records shipped with fsi (``fsi:elcentro_1940_ns.csv``);
- :mod:`fsi.motion.processing`: integration, baseline correction, Butterworth band-pass,
  scaling;
- :mod:`fsi.motion.spectra`: the exact piecewise-linear (Nigam–Jennings) oscillator response
  and the pseudo-acceleration response spectrum, in Numba;
- :mod:`fsi.motion.eurocode8`: the EN 1998-1 elastic spectra and spectrum-compatible
  accelerograms;
- :mod:`fsi.motion.ground`: the motion of a scene's ``[excitation]``, one accelerogram per axis.
"""
