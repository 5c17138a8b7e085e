from mtr_dyn.cli import main

raise SystemExit(main())
