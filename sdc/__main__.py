from sdc.cli import main

raise SystemExit(main())
