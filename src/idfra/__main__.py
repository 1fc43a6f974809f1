from idfra.cli import main

main()
