"""The demo sections of ``partfeeder demo``: one module per device, each with
``demo_section(out_dir) -> partfeeder.demo.Section``."""
