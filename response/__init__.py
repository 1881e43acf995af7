"""Inputs, runs, frequency responses, studies, plots, reports, and the ``lvtorsion`` command line.

Public names (``__all__``, the reference in docs/PYTHON.md) load with their modules on first use, so the
command line's start-up imports none of them.
"""

from modal_model.lazy import lazy_names

#: Public name -> the module that defines it.
_WHERE = {
    # inputs
    "Chug": ".signals",
    "SineDwell": ".signals",
    "Chirp": ".signals",
    "MeasuredTrace": ".signals",
    "read_trace": ".signals",
    # runs and frequency responses
    "TimeHistory": ".run",
    "transient_response": ".run",
    "run_fmu": ".run",
    "run_statespace": ".run",
    "FmuRunError": ".run",
    "FrequencyResponse": ".frequency",
    "frequency_response": ".frequency",
    "frequency_range": ".frequency",
    "default_band": ".frequency",
    # the main job, the sweep, the loads
    "Settings": ".compare",
    "Comparison": ".compare",
    "run_comparison": ".compare",
    "write_comparison": ".report.comparison",
    "Sweep": ".sweep",
    "run_sweep": ".sweep",
    "sweep_band": ".sweep",
    "TorqueDiagram": ".loads",
    "run_torque_diagram": ".loads",
    "sweep_torque_diagram": ".loads",
    # studies
    "Study": ".study.dispersion",
    "DispersionResult": ".study.dispersion",
    "make_study": ".study.dispersion",
    "run_study": ".study.dispersion",
    "run_dispersion": ".study.dispersion",
    "statistics": ".study.dispersion",
    "write_dispersion": ".study.dispersion_report",
    # the other commands' answers
    "case_summary": ".report.case_report",
    "propellant_modes": ".report.propellant_report",
    "grain_modes": ".report.propellant_report",
    "prony_report": ".report.propellant_report",
    "system_answer": ".report.system_report",
    "mode_shapes": ".report.system_report",
    "analog_answer": ".analog",
    "AnalogAnswer": ".analog",
    "nastran_deck": ".nastran_export",
    "NastranDeck": ".nastran_export",
    "MeasuredFRF": ".measured",
    "read_measured": ".measured",
    "correlate": ".correlation",
    "Correlation": ".correlation",
    "update": ".updating",
    "Update": ".updating",
    "updated_case": ".updating",
    # pictures
    "plot_bode": ".report.plots",
    "plot_time_histories": ".report.plots",
    "plot_sweep": ".report.plots",
    "plot_system_modes": ".report.plots",
    "plot_torque_diagram": ".report.plots",
}

__all__ = sorted(_WHERE)

__getattr__, __dir__ = lazy_names(__name__, _WHERE)
