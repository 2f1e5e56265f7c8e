"""judder.mbs"""
