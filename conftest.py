"""Test selection for the whole tree (tests/ and the doctests in src/)."""


#: single cases (parametrisations and doctests) of 2.5 s or more each, run only
#: with the slow tests so that ``pytest -m "not slow" -n 2`` stays under two
#: minutes; the other cases of the same tests stay in the quick loop
SLOW_CASES = (
    "test_feed_rate_is_printed_and_settable[plates-",
    "test_simulate_refuses_design_with_com_outside[fences --angles=-45,45 bracket]",
    "test_frictionless_fences_in_an_independent_radius_model[fences --angles=-45,45 bracket]",
    "test_example_runs_as_written[README.md:",
    "test_files_of_a_trap",
    "partfeeder.devices.jaw3d.design_jaw3d",
    "partfeeder.devices.plates.design_plates",
    "test_jaw3d_figures",
    "test_a_task_over_the_time_limit_is_an_error_row_and_the_batch_goes_on[dask]",
    "test_time_limit_stops_a_job",
    "test_design_errors",
    "test_a_task_over_the_time_limit_is_an_error_row_and_the_batch_goes_on[processes]",
    "test_cli_refusals_of_the_remaining_inputs_are_one_line",
    "test_trap_analysis_of_an_uploaded_trap",
    "test_workers_are_shared_fairly_between_clients",
    "test_upload_errors_match_the_cli",
    "test_squeeze_render.py::test_figures",
    "test_traps_with_edges_parallel_to_the_part_agree_with_brute_force",
)


def pytest_collection_modifyitems(config, items):  # type: ignore[no-untyped-def]
    import pytest

    for item in items:
        if any(s in item.nodeid for s in SLOW_CASES):
            item.add_marker(pytest.mark.slow)
