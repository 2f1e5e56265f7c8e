"""judder.tire"""
