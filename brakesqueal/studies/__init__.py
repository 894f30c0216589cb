"""What is run from scenario files, above analysis and cosim (the scenario type and its
validation are one layer below: ``brakesqueal.scenario``). One subpackage per topic, named
after its command, so that a command's code is found in one folder:

==============  ===========================================================================
``run``         one scenario's nonlinear response: ``run`` (``runner``, ``status``,
                ``summary``), ``cosim`` (``cosim_runner``), ``speed-study``, ``limit-cycle``
``stop``        braking stops in a quarter vehicle: ``stop``, ``disc-brake-stop``
``study``       parameter studies of the linear model (``study``, thesis Ch. 4)
``sweep``       sweeps on Dask with a resumable store (``sweep``)
``mistuning``   the mistuning design search (``mistuning-search``, Sec. 5.4.2)
``frf``         FRFs and model updating (``frf``, ``update``, Ch. 7)
``qep``         CEA of a model given by its matrices (``qep``)
``disc_brake``  the disc-brake CEA study and its convergence (``disc-brake``)
``model``       the model itself, not run: FE modal report (``fe-modes``), Modelica export
==============  ===========================================================================

Inside a topic the module names say the concern: ``spec`` (or ``files``) reads and validates
the file format, ``run`` (``runner`` for a single run) computes and writes the results folder,
``store``, ``summary``, ``results`` and ``status`` are what is written. The topics do not import
each other (``tests/test_layering.py``); ``scripting`` holds the functions of the public
scripting API (``brakesqueal.run`` and friends), thin calls of the topics' runners.
"""

__all__ = ["disc_brake", "frf", "mistuning", "model", "qep", "run", "scripting", "stop", "study", "sweep"]
