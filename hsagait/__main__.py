from hsagait.cli.app import main

main()
