from mtr_dyn.cli.commands import main

raise SystemExit(main())
