import sys

if sys.argv[1:] == ["--cmakedir"]:  # pybind11's convention, for find_package(simmodheli)
    from .cmake_dir import get_cmake_dir

    try:
        print(get_cmake_dir())
    except FileNotFoundError as exc:
        sys.stderr.write(f"simmodheli: {exc}\n")
        sys.exit(2)
    sys.exit(0)

try:
    from .cli.commands import main
except KeyboardInterrupt:  # the package's loading is covered by _interrupts.quiet_while_loading
    sys.stderr.write("simmodheli: interrupted while starting; wrote nothing\n")
    sys.exit(130)

sys.exit(main())
