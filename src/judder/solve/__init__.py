"""judder.solve"""
