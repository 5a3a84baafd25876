"""The data steps' builders: each ``main(argv)`` writes its datasets into ``--out`` from its campaigns."""
